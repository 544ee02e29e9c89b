# Shoal: the two set-up commands are `make run` and `make test`.
CARGO ?= cargo

.PHONY: run test build lint unit soak bench calibrate clean

## Build and start the main job. Until the viewer exists: calibrate the default species.
run: build
	./target/release/shoal calibrate

build:
	$(CARGO) build --release -p shoal-cli

## Everything CI runs: formatting, lints, all tests (optimized; see [profile.test]).
test: lint unit

lint:
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --workspace --all-targets -- -D warnings

unit:
	$(CARGO) test --workspace

## Long soaks, kept out of `make test`.
soak:
	$(CARGO) test --workspace -- --ignored

## Throughput figures (see benches/results/).
bench: build
	./target/release/shoal bench --physics-only --fish 1000 --steps 1000 --threads 1 --json
	./target/release/shoal bench --physics-only --fish 1000 --steps 1000 --threads 2 --json
	$(CARGO) bench -p shoal --bench body_step

calibrate: build
	./target/release/shoal calibrate

clean:
	$(CARGO) clean
