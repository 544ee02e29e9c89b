# Shoal: the two set-up commands are `make run` and `make test`.
CARGO ?= cargo
NPM ?= npm
# Where `make run` serves the viewer.
PORT ?= 8080
# Debian's Chromium runs the browser test (never a downloaded one); ffmpeg's ffprobe checks
# the video the page captures.
CHROMIUM ?= /usr/bin/chromium
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

VIEWER_SRC := $(shell find viewer/src viewer/index.html viewer/vite.config.ts viewer/tsconfig.json viewer/package.json -type f 2>/dev/null)

# The Python package's tests run in a virtual environment of their own.
PYTHON ?= python3
VENV ?= .venv

.PHONY: run test build page lint doc unit python viewer-test e2e film-test test-blender no-blender films stills system-deps soak fuzz bench bench-python bench-peers bench-scale bench-viewer calibrate clean

## Build the page and the binary, then serve the built-in scene to a browser (the URL is
## printed; PORT=0 picks a free port).
run: page build
	./target/release/shoal view --port $(PORT)

build:
	$(CARGO) build --release -p shoal-cli

## The viewer's packages, installed from its lock file when it changes.
viewer/node_modules/.package-lock.json: viewer/package-lock.json
	@command -v $(NPM) >/dev/null || { echo "the viewer needs Node.js (20.19 or later) and npm"; exit 1; }
	cd viewer && $(NPM) ci --no-audit --no-fund
	@touch $@

## The page (viewer/dist), rebuilt when its sources change.
viewer/dist/index.html: viewer/node_modules/.package-lock.json $(VIEWER_SRC)
	cd viewer && $(NPM) run build
	@touch $@

page: viewer/dist/index.html

## Everything CI runs: the system packages the browser test needs, the page and its unit
## tests, formatting, lints, the API docs (no broken links), all Rust tests (optimized; see
## [profile.test]; they include the layer check and the doc examples), the Python package's
## tests, the browser test, the film outputs (glTF validator, a rendered MP4), and the
## Blender import check where Debian's `blender` is installed (CI does not install it).
BLENDER ?= blender
HAVE_BLENDER := $(shell command -v $(BLENDER) >/dev/null 2>&1 && echo yes)
test: system-deps page viewer-test lint doc unit python e2e film-test $(if $(HAVE_BLENDER),test-blender,no-blender)

no-blender:
	@echo "test-blender skipped: no $(BLENDER) here (apt-get install blender python3-numpy to run it)"

## Chromium and ffmpeg from the distribution, when missing (apt's lists are refreshed only
## if the install fails without).
system-deps:
	@if [ -x $(CHROMIUM) ] && command -v ffmpeg >/dev/null; then \
	  echo "chromium and ffmpeg: present"; \
	else \
	  export DEBIAN_FRONTEND=noninteractive; \
	  $(SUDO) apt-get install -y chromium ffmpeg || \
	    { $(SUDO) apt-get update && $(SUDO) apt-get install -y chromium ffmpeg; }; \
	fi

lint:
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --workspace --all-targets -- -D warnings

## The library's API documentation, with every warning (a broken link, a missing doc) an error.
doc:
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc --no-deps -p shoal

unit:
	$(CARGO) test --workspace --exclude shoal-py

## The Python package: built with maturin into $(VENV) (`pip install ./python`, with the
## extras its tests use: Ray among them), then pytest. Its tests compare with the binary.
$(VENV)/bin/python:
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install --quiet --upgrade pip

python: $(VENV)/bin/python build
	$(VENV)/bin/pip install --quiet "./python[test,ray]"
	$(VENV)/bin/pytest -q python/tests

viewer-test: viewer/node_modules/.package-lock.json
	cd viewer && $(NPM) test

## The browser test: `shoal view` and its page in headless Chromium (screenshots and
## figures in test-artifacts/).
e2e: page build
	@[ -x $(CHROMIUM) ] || $(MAKE) system-deps
	CHROMIUM=$(CHROMIUM) node --test viewer/e2e/view.test.mjs

## The film outputs (docs/film.md): exported glTF files through the Khronos validator, a 3 s
## film and stills rendered by the page in headless Chromium, checked with ffprobe.
film-test: page build
	@[ -x $(CHROMIUM) ] || $(MAKE) system-deps
	CHROMIUM=$(CHROMIUM) node --test viewer/e2e/film.test.mjs

## Blender (Debian's, with python3-numpy: `apt-get install blender python3-numpy`) imports an
## exported go-fish and checks armatures, frame range and every joint's position.
FILM_TMP := test-artifacts/film
test-blender: build
	@command -v $(BLENDER) >/dev/null || { echo "test-blender needs Blender: apt-get install blender python3-numpy"; exit 1; }
	mkdir -p $(FILM_TMP)
	./target/release/shoal run scenes/go-fish.toml --duration 4 --out $(FILM_TMP)/blender.shoal --quiet
	./target/release/shoal export $(FILM_TMP)/blender.shoal --gltf $(FILM_TMP)/blender.glb --nodes-json $(FILM_TMP)/blender-nodes.json --quiet
	$(BLENDER) -b --factory-startup --python-exit-code 1 --python viewer/film/blender_check.py -- $(FILM_TMP)/blender.glb $(FILM_TMP)/blender-nodes.json \
	  > $(FILM_TMP)/blender.log 2>&1; s=$$?; grep -E "FIGURE|Error|blender check" $(FILM_TMP)/blender.log; exit $$s

## The paper's plates (scenes/plates/) as films, 1280 × 720 at 30 frames/s, in films/, each
## over the span its scene's `# film: FROM TO` line names (not part of `make test`: many
## minutes each on a software GPU).
PLATES := plate1-go-fish plate2-predator plate3-school plate4-courtship
films: page build
	mkdir -p films
	for p in $(PLATES); do \
	  set -- $$(sed -n 's/^# film: *//p' scenes/plates/$$p.toml); \
	  ./target/release/shoal render scenes/plates/$$p.toml --from $$1 --to $$2 --out films/$$p.mp4 || exit 1; \
	done

## The gallery's stills (docs/gallery.md): each plate at its scene's `# still: T` line.
stills: page build
	for p in $(PLATES); do \
	  ./target/release/shoal render scenes/plates/$$p.toml --still $$(sed -n 's/^# still: *//p' scenes/plates/$$p.toml) \
	    --size 960x540 --out docs/figures/$$p.png || exit 1; \
	done

## Long soaks, kept out of `make test`: every ignored test, among them the reef of 1,000
## fishes for 10^5 steps (crates/shoal/tests/soak.rs; its figures in benches/results/soak.md).
soak:
	$(CARGO) test --workspace --exclude shoal-py -- --ignored --nocapture

## The fuzz targets (proptest: the scene parser, the recording and snapshot readers, the
## WebSocket command parser) at FUZZ_CASES cases each; `make test` runs them at 2,000.
FUZZ_CASES ?= 100000
fuzz:
	FUZZ_CASES=$(FUZZ_CASES) $(CARGO) test -p shoal --test fuzz
	FUZZ_CASES=$(FUZZ_CASES) $(CARGO) test -p shoal-cli --bin shoal fuzz_

## Throughput figures (see benches/results/).
bench: build
	./target/release/shoal bench --fish 10000 --steps 300 --threads 1 --json
	./target/release/shoal bench --fish 10000 --steps 300 --threads 2 --json
	./target/release/shoal bench --physics-only --fish 1000 --steps 1000 --threads 1 --json
	./target/release/shoal bench --physics-only --fish 1000 --steps 1000 --threads 2 --json
	$(CARGO) bench -p shoal --bench body_step

## Python against the command line, and the swimming environments against Gymnasium's
## MuJoCo Swimmer-v5 (installs gymnasium[mujoco] into $(VENV)); see benches/results/.
bench-python: $(VENV)/bin/python build
	$(VENV)/bin/pip install --quiet "./python" "gymnasium[mujoco]"
	$(VENV)/bin/python python/benches/speed.py

## Shoal against its peers in one run: Mesa's BoidFlockers and a MuJoCo swimmer (installed
## into $(VENV) from benches/peers/requirements.txt); see benches/results/peers.md.
bench-peers: $(VENV)/bin/python build
	$(VENV)/bin/pip install --quiet -r benches/peers/requirements.txt
	$(VENV)/bin/python benches/peers/run.py --shoal target/release/shoal

## The viewer with crowds (docs/viewer.md, benches/results/viewer-crowd.md): 1,000 and 10,000
## fishes recorded, the page's JS cost per frame outside the browser (bundled as the page is),
## then the streams and the page in headless Chromium. About 5 minutes here.
CROWD_DIR ?= target/bench-viewer
bench-viewer: page build
	@[ -x $(CHROMIUM) ] || $(MAKE) system-deps
	mkdir -p $(CROWD_DIR)
	./target/release/shoal run viewer/e2e/thousand.toml --steps 400 --record-every 2 --threads 2 --quiet --out $(CROWD_DIR)/thousand.shoal
	./target/release/shoal run viewer/e2e/ten-thousand.toml --steps 400 --record-every 2 --threads 2 --quiet --out $(CROWD_DIR)/ten-thousand.shoal
	viewer/node_modules/.bin/esbuild viewer/bench/crowd.ts --bundle --platform=node --format=esm --log-level=warning --outfile=$(CROWD_DIR)/crowd.mjs
	node $(CROWD_DIR)/crowd.mjs $(CROWD_DIR)/thousand.shoal 60
	node $(CROWD_DIR)/crowd.mjs $(CROWD_DIR)/ten-thousand.shoal 60
	CHROMIUM=$(CHROMIUM) node viewer/bench/crowd-page.mjs --live viewer/e2e/ten-thousand.toml $(CROWD_DIR)/thousand.shoal $(CROWD_DIR)/ten-thousand.shoal

## The scale curve: the reef from 1,000 to 100,000 fishes (see benches/results/).
bench-scale: build
	./target/release/shoal bench --scale --threads 2

calibrate: build
	./target/release/shoal calibrate

clean:
	$(CARGO) clean
	rm -rf viewer/dist test-artifacts $(VENV)
