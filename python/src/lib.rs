//! `shoal._shoal`: the native module of the Python package (`python/shoal`). A thin layer over
//! the library's façade (`shoal::world::World`, `shoal::scene`, `shoal::record`): it converts
//! between Python and the façade's types, releases the GIL while the world steps, and turns
//! every error into a Python exception. The simulation itself is the library's.

use std::fs::File;
use std::io::BufWriter;
use std::path::PathBuf;

use glam::DVec3;
use numpy::ndarray::{Array1, Array2, Array3, Array4};
use numpy::{AllowTypeChange, IntoPyArray, PyArrayLikeDyn, PyUntypedArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyFileNotFoundError, PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};

use shoal::body::frame::com_velocity;
use shoal::body::topology::{MUSCLES, NODES};
use shoal::body::{BodyFrame, BodyState};
use shoal::hydro::FinCommand;
use shoal::record::capture;
use shoal::record::run::{Run, Snapshot};
use shoal::record::{Event, RecordError, RecordingWriter};
use shoal::scene::{self, Scene, SceneError as RustSceneError};
use shoal::world::{Command, FishId, World, WorldError};

create_exception!(
    _shoal,
    ShoalError,
    PyException,
    "Something Shoal was asked could not be done: a fish that is not alive, a snapshot of another world, a scene that cannot be read."
);
create_exception!(
    _shoal,
    SceneError,
    ShoalError,
    "An invalid scene. `diagnostics` lists every problem `shoal check` reports: dicts of file, line, column, field, kind, message (and expected, found, suggestion)."
);
create_exception!(
    _shoal,
    RecordingError,
    ShoalError,
    "A recording that cannot be written or read; the message says where it broke (byte offset, frame)."
);

thread_local! {
    /// A pool of one thread that is the calling thread itself: `install` on it runs inline,
    /// where a separate pool's worker would have to be woken for every call (tens of
    /// microseconds: the whole cost of `step(1)` on a small world). Built per thread, as a
    /// thread can belong to one such pool.
    static INLINE: Option<rayon::ThreadPool> =
        rayon::ThreadPoolBuilder::new().num_threads(1).use_current_thread().build().ok();
}

/// Runs `f` on `pool` (of `threads` threads), inline on the calling thread when one thread.
fn install<R: Send>(pool: &rayon::ThreadPool, threads: usize, f: impl FnOnce() -> R + Send) -> R {
    if threads == 1 {
        INLINE.with(|inline| match inline {
            Some(p) => p.install(f),
            None => pool.install(f),
        })
    } else {
        pool.install(f)
    }
}

/// Steps taken between two checks for Ctrl-C (and GIL re-acquisitions) in `World.step(n)`.
const SIGNAL_CHUNK: u64 = 64;

fn scene_error(py: Python<'_>, e: RustSceneError) -> PyErr {
    match e {
        RustSceneError::Io { ref source, .. } => {
            if source.kind() == std::io::ErrorKind::NotFound {
                PyFileNotFoundError::new_err(e.to_string())
            } else {
                PyOSError::new_err(e.to_string())
            }
        }
        RustSceneError::Invalid(ref diags) => {
            let err = SceneError::new_err(e.to_string());
            let list = PyList::empty(py);
            for d in diags {
                let item = PyDict::new(py);
                let set = || -> PyResult<()> {
                    item.set_item("file", &d.file)?;
                    item.set_item("line", d.line)?;
                    item.set_item("column", d.column)?;
                    item.set_item("field", &d.field)?;
                    item.set_item("kind", d.kind.as_str())?;
                    item.set_item("message", d.to_string())?;
                    item.set_item("expected", &d.expected)?;
                    item.set_item("found", d.found.as_deref())?;
                    item.set_item("suggestion", d.suggestion.as_deref())?;
                    list.append(&item)
                };
                if let Err(e) = set() {
                    return e;
                }
            }
            if let Err(e) = err.value(py).setattr("diagnostics", list) {
                return e;
            }
            err
        }
    }
}

fn world_error(e: WorldError) -> PyErr {
    ShoalError::new_err(e.to_string())
}

fn record_error(path: &std::path::Path, e: RecordError) -> PyErr {
    match e {
        RecordError::Io(io) if io.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(format!("{}: {io}", path.display()))
        }
        other => RecordingError::new_err(format!("{}: {other}", path.display())),
    }
}

/// A scene from a path (str or os.PathLike) or TOML text. A str with a newline or an `=` is
/// TOML text; any other str is a path.
fn load_scene(py: Python<'_>, source: &Bound<'_, PyAny>) -> PyResult<(Scene, String)> {
    let path: Option<PathBuf> = if let Ok(text) = source.extract::<String>() {
        if text.contains('\n') || text.contains('=') {
            let scene = scene::parse(&text, "<string>").map_err(|e| scene_error(py, e))?;
            return Ok((scene, "<string>".into()));
        }
        Some(PathBuf::from(text))
    } else if source.hasattr("__fspath__")? {
        Some(source.call_method0("__fspath__")?.extract::<PathBuf>()?)
    } else {
        None
    };
    let Some(path) = path else {
        return Err(PyTypeError::new_err(format!(
            "a scene is a path (str or os.PathLike) or TOML text, not {}",
            source.get_type().name()?
        )));
    };
    let scene = scene::load(&path).map_err(|e| scene_error(py, e))?;
    Ok((scene, path.display().to_string()))
}

fn json_to_py<'py>(py: Python<'py>, value: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| ShoalError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

fn event_dict<'py>(py: Python<'py>, e: &Event, time: f64, step: u64) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let (fish, other) = e.parties();
    d.set_item("kind", e.kind())?;
    d.set_item("time", time)?;
    d.set_item("step", step)?;
    d.set_item("fish", fish)?;
    d.set_item("other", other)?;
    match *e {
        Event::IntentionChanged { from, to, .. } => {
            d.set_item("from", shoal::mind::INTENTION_CODES.get(from as usize).copied())?;
            d.set_item("to", shoal::mind::INTENTION_CODES.get(to as usize).copied())?;
        }
        Event::CourtshipStage { stage, .. } => {
            d.set_item("stage", shoal::mind::courtship::Stage::NAMES.get(stage as usize).copied())?;
        }
        _ => {}
    }
    Ok(d)
}

fn finite(name: &str, v: f64) -> PyResult<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(PyValueError::new_err(format!("{name} must be a finite number, got {v}")))
    }
}

/// A 1-D float array of exactly `n` finite values.
fn vector(name: &str, a: &PyArrayLikeDyn<'_, f64, AllowTypeChange>, n: usize) -> PyResult<Vec<f64>> {
    if a.shape() != [n] {
        return Err(PyValueError::new_err(format!("{name} must have shape ({n},), got {:?}", a.shape())));
    }
    let v: Vec<f64> = a.as_array().iter().copied().collect();
    if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(PyValueError::new_err(format!("{name}[{i}] is {x}: every value must be finite")));
    }
    Ok(v)
}

struct Recorder {
    path: PathBuf,
    writer: RecordingWriter<BufWriter<File>>,
    every: u64,
    pending: Vec<shoal::world::WorldEvent>,
    life: shoal::record::lineage::LifeLog,
}

/// A simulated world: fishes, water, plants, food and the hook of one scene.
///
/// Arrays are indexed by fish slot (the `fish` ids that `command`, `set_muscles` and the
/// events use): row `i` of `nodes`, `com`, … is fish `i`. A fish that was eaten keeps its
/// row, frozen at its last pose, with `alive` False, until a fish added later takes the
/// slot. Every array is a fresh copy of the state (the world's bodies are stored fish by
/// fish, not coordinate by coordinate), so it stays valid and unchanged after later steps.
#[pyclass(module = "shoal", name = "World")]
struct PyWorld {
    world: World,
    scene: Scene,
    pool: rayon::ThreadPool,
    threads: usize,
    /// Events since the last `events()` call, with the time and step they happened at.
    events: Vec<(f64, u64, Event)>,
    recorder: Option<Recorder>,
}

impl PyWorld {
    fn build(scene: Scene, seed: Option<u64>, threads: usize) -> PyResult<Self> {
        let mut scene = scene;
        if let Some(s) = seed {
            scene.seed = s;
        }
        if threads == 0 {
            return Err(PyValueError::new_err("threads must be at least 1"));
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| ShoalError::new_err(format!("cannot start {threads} threads: {e}")))?;
        let world = scene::build_world(&scene);
        Ok(PyWorld { world, scene, pool, threads, events: Vec::new(), recorder: None })
    }

    fn id(&self, fish: i64) -> PyResult<FishId> {
        let live = u32::try_from(fish).ok().and_then(|slot| self.world.id(slot as usize));
        live.ok_or_else(|| {
            ShoalError::new_err(format!(
                "fish {fish} is not a live fish of this world (slots 0..{}; eaten or removed fishes cannot be steered)",
                self.world.state().fish.len()
            ))
        })
    }

    fn advance(&mut self, steps: u64) -> Result<(), RecordError> {
        let PyWorld { world, pool, events, recorder, threads, .. } = self;
        install(pool, *threads, || {
            for _ in 0..steps {
                world.step();
                let (t, n) = (world.time(), world.steps());
                events.extend(world.events().iter().filter_map(|e| Some((t, n, capture::event(*e)?))));
                if let Some(r) = recorder.as_mut() {
                    r.pending.extend_from_slice(world.events());
                    if n.is_multiple_of(r.every) {
                        let mut frame = capture::frame(world, &r.pending);
                        frame.life = r.life.entries(world);
                        r.pending.clear();
                        r.writer.write_frame(&frame)?;
                    }
                }
            }
            Ok(())
        })
    }

    fn per_fish<const K: usize>(&self, f: impl Fn(usize) -> [f64; K]) -> Vec<f64> {
        (0..self.world.state().fish.len()).flat_map(f).collect()
    }

    /// A (slots, 23, 3) array of each body's `nodes` (positions or velocities).
    fn node_array<'py>(
        &self,
        py: Python<'py>,
        nodes: impl Fn(&BodyState) -> &[DVec3; NODES],
    ) -> Bound<'py, PyAny> {
        let bodies = &self.world.state().bodies;
        let flat: Vec<f64> = bodies.iter().flat_map(|b| nodes(b).iter().flat_map(|p| p.to_array())).collect();
        Array3::from_shape_vec((bodies.len(), NODES, 3), flat)
            .expect("23 nodes of 3")
            .into_pyarray(py)
            .into_any()
    }

    /// A (slots, 3) array of one vector per slot.
    fn vec3_array<'py>(&self, py: Python<'py>, f: impl Fn(usize) -> DVec3) -> Bound<'py, PyAny> {
        let flat = self.per_fish(|i| f(i).to_array());
        Array2::from_shape_vec((flat.len() / 3, 3), flat).expect("3 per fish").into_pyarray(py).into_any()
    }

    fn com_velocity_of(&self, slot: usize) -> DVec3 {
        let st = self.world.state();
        com_velocity(&self.world.species()[st.fish[slot].species].body, &st.bodies[slot])
    }

    fn frame_of(&self, slot: usize) -> BodyFrame {
        let st = self.world.state();
        BodyFrame::of(&self.world.species()[st.fish[slot].species].body, &st.bodies[slot])
    }
}

#[pymethods]
impl PyWorld {
    /// The world of a scene: a path to a TOML file (str or os.PathLike) or the TOML text
    /// itself. `seed` replaces the scene's; `threads` is how many threads a step uses (the
    /// trajectory does not depend on it). Raises SceneError (with every diagnostic) for an
    /// invalid scene, FileNotFoundError for a missing file.
    #[staticmethod]
    #[pyo3(signature = (source, seed=None, threads=1))]
    fn from_scene(
        py: Python<'_>,
        source: &Bound<'_, PyAny>,
        seed: Option<u64>,
        threads: usize,
    ) -> PyResult<Self> {
        let (scene, _) = load_scene(py, source)?;
        PyWorld::build(scene, seed, threads)
    }

    /// The built-in default scene (`shoal run` with no file).
    #[staticmethod]
    #[pyo3(signature = (seed=None, threads=1))]
    fn default(seed: Option<u64>, threads: usize) -> PyResult<Self> {
        PyWorld::build(scene::default_scene(), seed, threads)
    }

    /// Advances the world `n` steps of `dt` seconds, with the GIL released (other Python
    /// threads run meanwhile). Ctrl-C stops it between steps with KeyboardInterrupt.
    #[pyo3(signature = (n=1))]
    fn step(&mut self, py: Python<'_>, n: u64) -> PyResult<()> {
        let mut left = n;
        while left > 0 {
            let chunk = left.min(SIGNAL_CHUNK);
            let result = py.detach(|| self.advance(chunk));
            if let Err(e) = result {
                let path = self.recorder.take().map(|r| r.path).unwrap_or_default();
                return Err(record_error(&path, e));
            }
            left -= chunk;
            py.check_signals()?;
        }
        Ok(())
    }

    /// Simulated time, seconds.
    #[getter]
    fn time(&self) -> f64 {
        self.world.time()
    }

    /// The time step, seconds.
    #[getter]
    fn dt(&self) -> f64 {
        self.world.dt()
    }

    /// Steps taken.
    #[getter]
    fn steps(&self) -> u64 {
        self.world.steps()
    }

    /// The world's seed.
    #[getter]
    fn seed(&self) -> u64 {
        self.world.seed()
    }

    /// Threads a step uses.
    #[getter]
    fn threads(&self) -> usize {
        self.threads
    }

    /// Number of fish slots: the rows of every per-fish array.
    #[getter]
    fn slots(&self) -> usize {
        self.world.state().fish.len()
    }

    /// Ids (slots) of the live fishes, ascending.
    #[getter]
    fn ids(&self) -> Vec<u32> {
        self.world.ids().map(|id| id.index).collect()
    }

    /// The species' names, by species index.
    #[getter]
    fn species(&self) -> Vec<String> {
        self.world.species().iter().map(|s| s.name.clone()).collect()
    }

    /// The resolved scene, as TOML text.
    #[getter]
    fn scene(&self) -> PyResult<String> {
        self.scene.to_toml().map_err(|e| ShoalError::new_err(e.to_string()))
    }

    /// Node positions, metres: float64 array (slots, 23, 3), a copy.
    #[getter]
    fn nodes<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        self.node_array(py, |b| &b.x)
    }

    /// Node velocities, metres per second: float64 array (slots, 23, 3), a copy.
    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        self.node_array(py, |b| &b.v)
    }

    /// Muscle contraction factors in [0, 1]: float64 array (slots, 12), a copy.
    #[getter]
    fn contractions<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        let st = self.world.state();
        let flat: Vec<f64> = st.bodies.iter().flat_map(|b| b.contraction).collect();
        let a = Array2::from_shape_vec((st.bodies.len(), MUSCLES), flat).expect("12 muscles");
        a.into_pyarray(py).into_any()
    }

    /// Centres of mass, metres: float64 array (slots, 3).
    #[getter]
    fn com<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        self.vec3_array(py, |i| self.frame_of(i).com)
    }

    /// Unit forward axes of the body frames (snout direction): float64 array (slots, 3).
    #[getter]
    fn heading<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        self.vec3_array(py, |i| self.frame_of(i).forward)
    }

    /// The body frames' axes: float64 array (slots, 3, 3) whose rows are each fish's unit
    /// forward (snout), left and up axes in world coordinates (so `axes[i] @ v` puts a world
    /// vector `v` in fish `i`'s body frame).
    #[getter]
    fn axes<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        let flat = self.per_fish(|i| {
            let f = self.frame_of(i);
            let mut a = [0.0; 9];
            a[..3].copy_from_slice(&f.forward.to_array());
            a[3..6].copy_from_slice(&f.left.to_array());
            a[6..].copy_from_slice(&f.up.to_array());
            a
        });
        Array3::from_shape_vec((flat.len() / 9, 3, 3), flat).expect("9 per fish").into_pyarray(py).into_any()
    }

    /// Velocities of the centres of mass, metres per second: float64 array (slots, 3).
    #[getter]
    fn com_velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        self.vec3_array(py, |i| self.com_velocity_of(i))
    }

    /// Speeds of the centres of mass, metres per second: float64 array (slots,).
    #[getter]
    fn speed<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        let flat = self.per_fish(|i| [self.com_velocity_of(i).length()]);
        Array1::from_vec(flat).into_pyarray(py).into_any()
    }

    /// Body lengths, metres: float64 array (slots,).
    #[getter]
    fn body_length<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        let st = self.world.state();
        let flat = self.per_fish(|i| [self.world.species()[st.fish[i].species].body.length]);
        Array1::from_vec(flat).into_pyarray(py).into_any()
    }

    /// Which slots hold a live fish: bool array (slots,).
    #[getter]
    fn alive<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        let a: Vec<bool> = self.world.state().fish.iter().map(|f| f.alive).collect();
        Array1::from_vec(a).into_pyarray(py).into_any()
    }

    /// The bodies of `fish` (ids; every slot when None) in one pass: a tuple of nodes
    /// (k, 23, 3), node velocities (k, 23, 3), centres of mass (k, 3), their velocities
    /// (k, 3) and the body frames' axes (k, 3, 3), as the properties of those names give
    /// them. For loops that read the state every step (the swimming environments).
    #[pyo3(signature = (fish=None))]
    #[allow(clippy::type_complexity)]
    fn bodies<'py>(
        &self,
        py: Python<'py>,
        fish: Option<Vec<i64>>,
    ) -> PyResult<(
        Bound<'py, PyAny>,
        Bound<'py, PyAny>,
        Bound<'py, PyAny>,
        Bound<'py, PyAny>,
        Bound<'py, PyAny>,
    )> {
        let st = self.world.state();
        let slots: Vec<usize> = match fish {
            None => (0..st.fish.len()).collect(),
            Some(ids) => ids
                .iter()
                .map(|&f| {
                    usize::try_from(f).ok().filter(|&i| i < st.fish.len()).ok_or_else(|| {
                        PyValueError::new_err(format!(
                            "fish {f} is not a slot of this world (0..{})",
                            st.fish.len()
                        ))
                    })
                })
                .collect::<PyResult<_>>()?,
        };
        let k = slots.len();
        let (mut x, mut v) = (Vec::with_capacity(k * NODES * 3), Vec::with_capacity(k * NODES * 3));
        let (mut c, mut cv, mut ax) =
            (Vec::with_capacity(k * 3), Vec::with_capacity(k * 3), Vec::with_capacity(k * 9));
        for &i in &slots {
            let (b, model) = (&st.bodies[i], &self.world.species()[st.fish[i].species].body);
            x.extend(b.x.iter().flat_map(|p| p.to_array()));
            v.extend(b.v.iter().flat_map(|p| p.to_array()));
            let f = BodyFrame::of(model, b);
            c.extend(f.com.to_array());
            cv.extend(com_velocity(model, b).to_array());
            for a in [f.forward, f.left, f.up] {
                ax.extend(a.to_array());
            }
        }
        let shape3 = |d: Vec<f64>| Array3::from_shape_vec((k, NODES, 3), d).expect("23 × 3 a fish");
        let shape2 = |d: Vec<f64>| Array2::from_shape_vec((k, 3), d).expect("3 a fish");
        Ok((
            shape3(x).into_pyarray(py).into_any(),
            shape3(v).into_pyarray(py).into_any(),
            shape2(c).into_pyarray(py).into_any(),
            shape2(cv).into_pyarray(py).into_any(),
            Array3::from_shape_vec((k, 3, 3), ax).expect("9 a fish").into_pyarray(py).into_any(),
        ))
    }

    /// The swimming environments' observations of `fish` (ids) swimming to `targets` (k, 3)
    /// metres: float32 (k, 145) rows of, in each fish's body frame (forward, left, up) and in
    /// body lengths, its 23 node positions relative to its centre of mass (69 values, node by
    /// node), its node velocities relative to the centre of mass's (69), the centre of
    /// mass's velocity (3), the unit direction to the target (3) and the distance to it (1);
    /// with the distances (k,) and whether each row is finite (k,) (a row that is not is
    /// zeros). See `shoal.envs`.
    #[allow(clippy::type_complexity)]
    fn swim_observations<'py>(
        &self,
        py: Python<'py>,
        fish: Vec<i64>,
        targets: PyArrayLikeDyn<'_, f64, AllowTypeChange>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        const OBS: usize = NODES * 6 + 7;
        let k = fish.len();
        if targets.shape() != [k, 3] {
            return Err(PyValueError::new_err(format!(
                "targets must have shape ({k}, 3), got {:?}",
                targets.shape()
            )));
        }
        let t = targets.as_array();
        let st = self.world.state();
        let mut obs = vec![0f32; k * OBS];
        let mut dist = vec![0f64; k];
        let mut finite = vec![false; k];
        for (row, &f) in fish.iter().enumerate() {
            let i = usize::try_from(f).ok().filter(|&i| i < st.fish.len()).ok_or_else(|| {
                PyValueError::new_err(format!("fish {f} is not a slot of this world (0..{})", st.fish.len()))
            })?;
            let (b, model) = (&st.bodies[i], &self.world.species()[st.fish[i].species].body);
            let fr = BodyFrame::of(model, b);
            let vc = com_velocity(model, b);
            let bl = model.length;
            let local = |d: DVec3| [d.dot(fr.forward), d.dot(fr.left), d.dot(fr.up)];
            let to = DVec3::new(t[[row, 0]], t[[row, 1]], t[[row, 2]]) - fr.com;
            let d = to.length();
            let mut o = Vec::with_capacity(OBS);
            o.extend(b.x.iter().flat_map(|&p| local(p - fr.com)).map(|c| c / bl));
            o.extend(b.v.iter().flat_map(|&v| local(v - vc)).map(|c| c / bl));
            o.extend(local(vc).map(|c| c / bl));
            o.extend(local(to / d.max(1e-12)));
            o.push(d / bl);
            if o.iter().all(|c| c.is_finite()) {
                for (dst, src) in obs[row * OBS..(row + 1) * OBS].iter_mut().zip(&o) {
                    *dst = *src as f32;
                }
                dist[row] = d / bl;
                finite[row] = true;
            }
        }
        Ok((
            Array2::from_shape_vec((k, OBS), obs).expect("145 a fish").into_pyarray(py).into_any(),
            Array1::from_vec(dist).into_pyarray(py).into_any(),
            Array1::from_vec(finite).into_pyarray(py).into_any(),
        ))
    }

    /// The per-fish table, one row per slot, as a dict of equal-length numpy arrays (ready for
    /// `pandas.DataFrame`): id, generation, species (name), sex ("male"/"female"), alive,
    /// intention and behavior (names), hunger, libido, fear (in [0, 1]; 0 while the world's
    /// minds are off).
    fn table<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let np = py.import("numpy")?;
        let st = self.world.state();
        let n = st.fish.len();
        let d = PyDict::new(py);
        let col = |name: &str, values: Bound<'py, PyAny>| d.set_item(name, values);
        col("id", Array1::from_iter(0..n as u32).into_pyarray(py).into_any())?;
        col(
            "generation",
            Array1::from_iter(st.fish.iter().map(|f| f.generation)).into_pyarray(py).into_any(),
        )?;
        let strings = |v: Vec<&str>| np.call_method1("array", (v, "U"));
        col(
            "species",
            strings(st.fish.iter().map(|f| self.world.species()[f.species].name.as_str()).collect())?,
        )?;
        col("sex", strings(st.fish.iter().map(|f| if f.male { "male" } else { "female" }).collect())?)?;
        col("alive", Array1::from_iter(st.fish.iter().map(|f| f.alive)).into_pyarray(py).into_any())?;
        col("intention", strings(st.minds.iter().map(|m| m.intention.name()).collect())?)?;
        col(
            "behavior",
            strings(
                st.minds
                    .iter()
                    .map(|m| shoal::behavior::BEHAVIOR_CODES.get(m.behavior as usize).copied().unwrap_or("?"))
                    .collect(),
            )?,
        )?;
        col("hunger", Array1::from_iter(st.minds.iter().map(|m| m.hunger)).into_pyarray(py).into_any())?;
        col("libido", Array1::from_iter(st.minds.iter().map(|m| m.libido)).into_pyarray(py).into_any())?;
        col("fear", Array1::from_iter(st.minds.iter().map(|m| m.fear)).into_pyarray(py).into_any())?;
        Ok(d)
    }

    /// The events since the last call (or since the world was made), oldest first: dicts of
    /// kind, time, step, fish and other (the second fish, or the food particle for
    /// `food_eaten`; None when there is none), plus from/to for `intention_changed` and stage
    /// for `courtship_stage`.
    fn events<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for (t, n, e) in self.events.drain(..) {
            list.append(event_dict(py, &e, t, n)?)?;
        }
        Ok(list)
    }

    /// Steers a fish through its motor controllers (§2.3, §2.4), as its behavior routines
    /// would: `swim` the swim-MC's speed in [0, 1], `turn` degrees (positive left), `pitch`
    /// in [−1, 1] (positive nose up), `steer` in [−1, 1] (steering while swimming, positive
    /// left), `brake` in [0, 1], `mouth` open or closed. The fish's mind leaves it alone until
    /// `release`.
    #[pyo3(signature = (fish, *, swim=None, turn=None, pitch=None, steer=None, brake=None, mouth=None))]
    #[allow(clippy::too_many_arguments)] // Python's keyword arguments, one per motor input
    fn command(
        &mut self,
        fish: i64,
        swim: Option<f64>,
        turn: Option<f64>,
        pitch: Option<f64>,
        steer: Option<f64>,
        brake: Option<f64>,
        mouth: Option<bool>,
    ) -> PyResult<()> {
        let id = self.id(fish)?;
        let mut commands = Vec::new();
        if let Some(v) = swim {
            commands.push(Command::Swim { speed: in_range("swim", v, 0.0, 1.0)? });
        }
        if let Some(v) = turn {
            commands.push(Command::Turn { degrees: finite("turn", v)? });
        }
        if let Some(v) = pitch {
            commands.push(Command::Pitch { amount: in_range("pitch", v, -1.0, 1.0)? });
        }
        if let Some(v) = steer {
            commands.push(Command::Steer { amount: in_range("steer", v, -1.0, 1.0)? });
        }
        if let Some(v) = brake {
            commands.push(Command::Brake { amount: in_range("brake", v, 0.0, 1.0)? });
        }
        if let Some(open) = mouth {
            commands.push(Command::Mouth { open });
        }
        if commands.is_empty() {
            return Err(PyTypeError::new_err(
                "command() needs one of swim=, turn=, pitch=, steer=, brake=, mouth=",
            ));
        }
        for c in commands {
            self.world.command(id, c).map_err(world_error)?;
        }
        Ok(())
    }

    /// Sets the twelve muscle contractions of a fish directly, each in [0, 1] (muscle order
    /// of the body: see `shoal.MUSCLES`), held every step until changed or released. The
    /// fish's mind and motor controllers leave it alone until `release`.
    fn set_muscles(
        &mut self,
        fish: i64,
        contractions: PyArrayLikeDyn<'_, f64, AllowTypeChange>,
    ) -> PyResult<()> {
        let id = self.id(fish)?;
        let v = vector("contractions", &contractions, MUSCLES)?;
        if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !(0.0..=1.0).contains(*x)) {
            return Err(PyValueError::new_err(format!("contractions[{i}] is {x}: each must be in [0, 1]")));
        }
        let mut m = [0.0; MUSCLES];
        m.copy_from_slice(&v);
        self.world.command(id, Command::Muscles(m)).map_err(world_error)
    }

    /// Sets the muscles of several fishes at once: `fish` an int array (k,), `contractions`
    /// a float array (k, 12) in [0, 1]. The same as calling `set_muscles` for each.
    fn set_muscles_many(
        &mut self,
        fish: Vec<i64>,
        contractions: PyArrayLikeDyn<'_, f64, AllowTypeChange>,
    ) -> PyResult<()> {
        let k = fish.len();
        if contractions.shape() != [k, MUSCLES] {
            return Err(PyValueError::new_err(format!(
                "contractions must have shape ({k}, {MUSCLES}), got {:?}",
                contractions.shape()
            )));
        }
        let a = contractions.as_array();
        if let Some(x) = a.iter().find(|x| !(0.0..=1.0).contains(*x)) {
            return Err(PyValueError::new_err(format!("contraction {x}: each must be finite and in [0, 1]")));
        }
        let ids = fish.iter().map(|&f| self.id(f)).collect::<PyResult<Vec<_>>>()?;
        for (row, id) in ids.into_iter().enumerate() {
            let mut m = [0.0; MUSCLES];
            for (j, v) in m.iter_mut().enumerate() {
                *v = a[[row, j]];
            }
            self.world.command(id, Command::Muscles(m)).map_err(world_error)?;
        }
        Ok(())
    }

    /// Sets the muscles and fin angles of several fishes at once: `fish` ids (k,),
    /// `contractions` (k, 12) in [0, 1] and `fins` (k, 2): each fish's left and right fin
    /// angles γ in [π/4, π] (yaw and brake 0). The same as `set_muscles` and `set_fins` for
    /// each, in one call.
    fn set_controls(
        &mut self,
        fish: Vec<i64>,
        contractions: PyArrayLikeDyn<'_, f64, AllowTypeChange>,
        fins: PyArrayLikeDyn<'_, f64, AllowTypeChange>,
    ) -> PyResult<()> {
        let k = fish.len();
        if fins.shape() != [k, 2] {
            return Err(PyValueError::new_err(format!(
                "fins must have shape ({k}, 2), got {:?}",
                fins.shape()
            )));
        }
        let (lo, hi) = (std::f64::consts::FRAC_PI_4, std::f64::consts::PI);
        let f = fins.as_array();
        if let Some(x) = f.iter().find(|x| !(lo..=hi).contains(*x)) {
            return Err(PyValueError::new_err(format!("fin angle {x}: each must be finite and in [π/4, π]")));
        }
        self.set_muscles_many(fish.clone(), contractions)?;
        for (row, &fid) in fish.iter().enumerate() {
            let id = self.id(fid)?;
            let cmd = FinCommand { left: f[[row, 0]], right: f[[row, 1]], ..FinCommand::default() };
            self.world.command(id, Command::Fins(cmd)).map_err(world_error)?;
        }
        Ok(())
    }

    /// Sets a fish's pectoral fins directly (§2.4): `left` and `right` angles γ in radians in
    /// [π/4, π] (π/2 neutral: no force; below it the fin pushes the snout up, above it down,
    /// π is across the flow), `yaw` the sideways deflection in [−1, 1] (positive yaws left),
    /// `brake` in [0, 1]. Held until changed or released; the mind and motor controllers
    /// leave the fish alone until `release`.
    #[pyo3(signature = (fish, left=std::f64::consts::FRAC_PI_2, right=std::f64::consts::FRAC_PI_2, yaw=0.0, brake=0.0))]
    fn set_fins(&mut self, fish: i64, left: f64, right: f64, yaw: f64, brake: f64) -> PyResult<()> {
        let id = self.id(fish)?;
        let (lo, hi) = (std::f64::consts::FRAC_PI_4, std::f64::consts::PI);
        let fins = FinCommand {
            left: in_range("left", left, lo, hi)?,
            right: in_range("right", right, lo, hi)?,
            yaw: in_range("yaw", yaw, -1.0, 1.0)?,
            brake: in_range("brake", brake, 0.0, 1.0)?,
        };
        self.world.command(id, Command::Fins(fins)).map_err(world_error)
    }

    /// Gives a fish back to its motor controllers and (in an autonomous world) its mind.
    fn release(&mut self, fish: i64) -> PyResult<()> {
        let id = self.id(fish)?;
        self.world.release(id).map_err(world_error)
    }

    /// Adds a fish of a species (its name or index in `species`) at rest at `position`
    /// (metres), heading along `heading`; returns its id (a free slot is reused).
    #[pyo3(signature = (species, position, heading=[1.0, 0.0, 0.0]))]
    fn add_fish(
        &mut self,
        species: &Bound<'_, PyAny>,
        position: [f64; 3],
        heading: [f64; 3],
    ) -> PyResult<u32> {
        let index = if let Ok(name) = species.extract::<String>() {
            self.world.species().iter().position(|s| s.name == name).ok_or_else(|| {
                let names: Vec<&str> = self.world.species().iter().map(|s| s.name.as_str()).collect();
                ShoalError::new_err(format!("no species {name:?} in this world (it has {names:?})"))
            })?
        } else {
            species.extract::<usize>()?
        };
        for (name, v) in [("position", position), ("heading", heading)] {
            for x in v {
                finite(name, x)?;
            }
        }
        let h = DVec3::from_array(heading);
        if h.length() < 1e-9 {
            return Err(PyValueError::new_err("heading must not be zero"));
        }
        let id =
            self.world.add_fish(index, DVec3::from_array(position), h.normalize()).map_err(world_error)?;
        Ok(id.index)
    }

    /// Removes a live fish (its slot is reused by the next fish added).
    fn remove_fish(&mut self, fish: i64) -> PyResult<()> {
        let id = self.id(fish)?;
        self.world.remove_fish(id).map_err(world_error)
    }

    /// Runs only the bodies (motor, forces, integrate): no environment, senses, minds or
    /// contacts, and so no walls. What `shoal bench --physics-only` and the swimming
    /// environments use.
    fn set_physics_only(&mut self, on: bool) {
        self.world.set_physics_only(on);
    }

    /// Whether the minds and behavior routines run (True for a scene's world).
    #[getter]
    fn get_autonomous(&self) -> bool {
        self.world.autonomous()
    }

    #[setter]
    fn set_autonomous(&mut self, on: bool) {
        self.world.set_autonomous(on);
    }

    /// Health counters over the run: nonfinite_resets, obstacle_penetrations,
    /// fish_interpenetrations, rock_contacts, and energy_bound (the integrator's energy
    /// bound: clamps, clamps_per_s, removed_j, muscle_work_j, removed_fraction, seconds).
    fn health<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.world.health())
    }

    /// The world's state as bytes (the JSON snapshot `shoal run --snapshot` writes, which
    /// `shoal resume` also reads). `restore` puts it back, here or in a world of the same
    /// scene.
    fn snapshot<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let text = self.scene()?;
        let snap = Snapshot::of(text, &self.world, 0);
        let json = serde_json::to_vec(&snap).map_err(|e| ShoalError::new_err(e.to_string()))?;
        Ok(PyBytes::new(py, &json))
    }

    /// Puts back a state from `snapshot()`. Raises ShoalError, changing nothing, for bytes
    /// that are not a snapshot or a snapshot of another scene's world. Pending events are
    /// dropped.
    fn restore(&mut self, data: &[u8]) -> PyResult<()> {
        let text = std::str::from_utf8(data)
            .map_err(|e| ShoalError::new_err(format!("not a Shoal snapshot: {e}")))?;
        let snap = Snapshot::from_json(text).map_err(ShoalError::new_err)?;
        // The state alone could fit another scene of the same species; the scene it came
        // from (its seed aside: the state carries its own) must be this world's.
        let mut theirs = scene::parse(&snap.scene, "(the snapshot's scene)")
            .map_err(|e| ShoalError::new_err(e.to_string()))?;
        theirs.seed = self.scene.seed;
        if theirs.to_toml().ok() != self.scene.to_toml().ok() {
            return Err(ShoalError::new_err(format!(
                "the snapshot does not fit this world: it is of scene {:?}, this world of scene {:?} (or of another version of it)",
                theirs.name, self.scene.name
            )));
        }
        self.world.restore(snap.state).map_err(world_error)?;
        self.events.clear();
        Ok(())
    }

    /// Starts recording to a `.shoal` file, a frame every `every` steps (what `shoal view
    /// --replay` and `shoal metrics` read). A recording already going is finished first.
    #[pyo3(signature = (path, every=1))]
    fn record(&mut self, path: PathBuf, every: u64) -> PyResult<()> {
        if every == 0 {
            return Err(PyValueError::new_err("every must be at least 1"));
        }
        self.stop_recording()?;
        let header = capture::header(&self.scene, &self.world);
        let writer = RecordingWriter::create(&path, &header).map_err(|e| record_error(&path, e))?;
        self.recorder = Some(Recorder { path, writer, every, pending: Vec::new(), life: Default::default() });
        Ok(())
    }

    /// Finishes the recording, if one is going; returns the frames written.
    fn stop_recording(&mut self) -> PyResult<u64> {
        match self.recorder.take() {
            None => Ok(0),
            Some(r) => {
                let n = r.writer.frames_written();
                r.writer.finish().map_err(|e| record_error(&r.path, e))?;
                Ok(n)
            }
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "<shoal.World {:?}: {} fishes, t = {:.3} s, step {}>",
            self.scene.name,
            self.world.state().live_count(),
            self.world.time(),
            self.world.steps()
        )
    }
}

fn in_range(name: &str, v: f64, lo: f64, hi: f64) -> PyResult<f64> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(PyValueError::new_err(format!("{name} must be in [{lo}, {hi}], got {v}")))
    }
}

/// Runs a scene headless as `shoal run` does and returns its summary (the JSON of
/// `--summary-json`) as a dict: steps, fish, seed, events, school, health,
/// trajectory_hash. `duration` in simulated seconds or `steps` (default 60 s); `record` a
/// `.shoal` path to record to. The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (scene, duration=None, steps=None, seed=None, threads=1, record=None))]
fn run<'py>(
    py: Python<'py>,
    scene: &Bound<'py, PyAny>,
    duration: Option<f64>,
    steps: Option<u64>,
    seed: Option<u64>,
    threads: usize,
    record: Option<PathBuf>,
) -> PyResult<Bound<'py, PyAny>> {
    let (mut sc, _) = load_scene(py, scene)?;
    if let Some(s) = seed {
        sc.seed = s;
    }
    let steps = match (steps, duration) {
        (Some(_), Some(_)) => return Err(PyTypeError::new_err("give duration or steps, not both")),
        (Some(n), None) => n,
        (None, Some(d)) if d.is_finite() && d >= 0.0 => (d / sc.dt).round() as u64,
        (None, Some(d)) => {
            return Err(PyValueError::new_err(format!("duration must be finite and ≥ 0, got {d}")))
        }
        (None, None) => (60.0 / sc.dt).round() as u64,
    };
    if threads == 0 {
        return Err(PyValueError::new_err("threads must be at least 1"));
    }
    let world = scene::build_world(&sc);
    let mut writer = match &record {
        Some(p) => {
            Some(RecordingWriter::create(p, &capture::header(&sc, &world)).map_err(|e| record_error(p, e))?)
        }
        None => None,
    };
    let mut r = Run::new(&sc, world, 1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| ShoalError::new_err(format!("cannot start {threads} threads: {e}")))?;
    let mut done = 0;
    while done < steps {
        let chunk = (steps - done).min(SIGNAL_CHUNK * 4);
        let result: Result<(), RecordError> = py.detach(|| {
            install(&pool, threads, || {
                for k in done..done + chunk {
                    if let (Some(frame), Some(w)) = (r.step(k + 1 == steps), writer.as_mut()) {
                        w.write_frame(&frame)?;
                    }
                }
                Ok(())
            })
        });
        result.map_err(|e| record_error(record.as_deref().unwrap_or(std::path::Path::new("")), e))?;
        done += chunk;
        py.check_signals()?;
    }
    if let (Some(w), Some(p)) = (writer, &record) {
        w.finish().map_err(|e| record_error(p, e))?;
    }
    json_to_py(py, &r.summary(false))
}

/// Checks a scene as `shoal check` does: returns its diagnostics (empty when it is valid),
/// each a dict of file, line, column, field, kind, message.
#[pyfunction]
fn check<'py>(py: Python<'py>, scene: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    match load_scene(py, scene) {
        Ok(_) => Ok(PyList::empty(py).into_any()),
        Err(e) if e.is_instance_of::<SceneError>(py) => e.value(py).getattr("diagnostics"),
        Err(e) => Err(e),
    }
}

/// Reads a `.shoal` recording whole: a dict of `header` (the recording's header as a dict:
/// scene, species, dt, seed, codes …), `step` and `time` (frames,), `nodes` float32
/// (frames, slots, 23, 3) with NaN where a slot holds no live fish, `alive` bool (frames,
/// slots), `species` int16 (slots,; −1 for a slot never seen), `intention`, `behavior`,
/// `motor` uint8 and `hunger`, `libido`, `fear` float32 (frames, slots), `events` (a list
/// of dicts as `World.events` gives them) and `truncated` (True when the file was cut off
/// after its last whole frame). Raises RecordingError naming the byte offset and frame
/// where a corrupt file broke.
#[pyfunction]
fn read_recording<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let rec = py.detach(|| {
        let file = File::open(&path).map_err(RecordError::Io)?;
        shoal::record::read_all(std::io::BufReader::new(file))
    });
    let rec = rec.map_err(|e| record_error(&path, e))?;
    let f = rec.frames.len();
    let s = rec.frames.iter().flat_map(|fr| fr.fishes.iter().map(|x| x.id as usize + 1)).max().unwrap_or(0);
    let mut nodes = Array4::<f32>::from_elem((f, s, NODES, 3), f32::NAN);
    let mut alive = Array2::<bool>::from_elem((f, s), false);
    let mut species = Array1::<i16>::from_elem(s, -1);
    let mut codes = [(); 3].map(|_| Array2::<u8>::zeros((f, s)));
    let mut drives = [(); 3].map(|_| Array2::<f32>::zeros((f, s)));
    let events = PyList::empty(py);
    for (k, fr) in rec.frames.iter().enumerate() {
        for x in &fr.fishes {
            let i = x.id as usize;
            alive[[k, i]] = true;
            species[i] = x.species as i16;
            for (n, p) in x.nodes.iter().enumerate() {
                for c in 0..3 {
                    nodes[[k, i, n, c]] = p[c];
                }
            }
            codes[0][[k, i]] = x.intention;
            codes[1][[k, i]] = x.behavior;
            codes[2][[k, i]] = x.motor;
            drives[0][[k, i]] = x.hunger;
            drives[1][[k, i]] = x.libido;
            drives[2][[k, i]] = x.fear;
        }
        for e in &fr.events {
            events.append(event_dict(py, e, fr.time, fr.step)?)?;
        }
    }
    let d = PyDict::new(py);
    d.set_item("header", json_to_py(py, &rec.header)?)?;
    d.set_item("step", Array1::from_iter(rec.frames.iter().map(|fr| fr.step)).into_pyarray(py))?;
    d.set_item("time", Array1::from_iter(rec.frames.iter().map(|fr| fr.time)).into_pyarray(py))?;
    d.set_item("nodes", nodes.into_pyarray(py))?;
    d.set_item("alive", alive.into_pyarray(py))?;
    d.set_item("species", species.into_pyarray(py))?;
    let [intention, behavior, motor] = codes;
    d.set_item("intention", intention.into_pyarray(py))?;
    d.set_item("behavior", behavior.into_pyarray(py))?;
    d.set_item("motor", motor.into_pyarray(py))?;
    let [hunger, libido, fear] = drives;
    d.set_item("hunger", hunger.into_pyarray(py))?;
    d.set_item("libido", libido.into_pyarray(py))?;
    d.set_item("fear", fear.into_pyarray(py))?;
    d.set_item("events", events)?;
    // The life its frames carry (format version 2), as a run summary's `life`; None without.
    let names = rec.header.species.iter().map(|s| s.name.clone()).collect();
    match shoal::record::lineage::LifeReport::from_frames(&rec.frames, names) {
        Some(life) => d.set_item("life", json_to_py(py, &life)?)?,
        None => d.set_item("life", py.None())?,
    }
    d.set_item("truncated", rec.summary.truncated)?;
    Ok(d)
}

/// The native module: the `World` class, `run`, `check`, `read_recording` and the exceptions.
#[pymodule]
fn _shoal(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<PyWorld>()?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(read_recording, m)?)?;
    m.add("ShoalError", py.get_type::<ShoalError>())?;
    m.add("SceneError", py.get_type::<SceneError>())?;
    m.add("RecordingError", py.get_type::<RecordingError>())?;
    m.add("NODES", NODES)?;
    m.add("MUSCLES", MUSCLES)?;
    // The muscles in index order (`set_muscles`): gap g joins ring g to ring g + 1; four
    // lengthwise springs a gap, at the rings' corners 0–3 (0 and 3 on the left).
    let table: Vec<(usize, &str)> = (0..MUSCLES)
        .map(|i| (i / 4 + 1, if shoal::body::topology::is_left_corner(i % 4) { "left" } else { "right" }))
        .collect();
    m.add("MUSCLE_TABLE", table)?;
    m.add("INTENTIONS", shoal::mind::INTENTION_CODES.to_vec())?;
    m.add("BEHAVIORS", shoal::behavior::BEHAVIOR_CODES.to_vec())?;
    m.add("VERSION", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
