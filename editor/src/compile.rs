//! The compile worker: checking, code generation and pipeline creation off the UI thread.
//!
//! Compiling a material and building its pipeline takes from a few to hundreds of milliseconds
//! (naga's front end, then the driver's shader compiler; lavapipe is slow). Doing it in the frame
//! stalls the UI on every connect, as users of other editors report. So the UI thread only sends
//! [`Job`]s (the document text, tagged with the revision it was taken at) and polls for
//! [`Compiled`] results; the worker waits until no newer job came for [`IDLE_DELAY`] (a drag
//! sends many), or starts at once for an urgent job (a drag ended), and always compiles the
//! newest job it holds. A result whose revision is not the newest requested is stale and the
//! caller drops it ([`CompileWorker::poll`]); meanwhile the last good preview stays on screen.

use matgraph_codegen::{Options, Precision, Shader};
use matgraph_graph::{Diagnostics, Material};
use matgraph_preview::Textures;
use matgraph_preview::live::{MaterialBuilder, PreparedMaterial};
use std::path::PathBuf;
use std::sync::mpsc::{self, RecvTimeoutError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How long the document must stay unchanged before a compile starts.
pub const IDLE_DELAY: Duration = Duration::from_millis(150);

/// The last material that compiled, for the preview, the code panel, the thumbnails and the
/// reference (the preview keeps it on screen while newer compiles fail).
pub struct Good {
    pub revision: u64,
    pub material: Material,
    pub shader: Shader,
    pub textures: Textures,
}

/// One compile request.
#[derive(Clone, Debug)]
pub struct Job {
    /// The tag of the result: the document revision the text was taken at.
    pub revision: u64,
    pub text: String,
    /// The material file's folder (texture defaults are relative to it).
    pub base: PathBuf,
    pub precision: Precision,
    /// Start without the idle delay (a drag ended, a file was opened).
    pub urgent: bool,
}

/// What a compile found.
pub struct Compiled {
    pub revision: u64,
    pub precision: Precision,
    /// Every diagnostic, warnings included.
    pub diagnostics: Diagnostics,
    /// Without errors: the material, its shader and (with a GPU) its pipeline.
    pub output: Option<Output>,
    /// Wall time of check + codegen + pipeline creation.
    pub took: Duration,
}

/// A material that compiled.
pub struct Output {
    pub material: Material,
    pub shader: Shader,
    /// The texture defaults' images, loaded (for the CPU reference too).
    pub textures: Textures,
    /// The pipeline built on the preview's device; `None` without a GPU; an error when wgpu
    /// refused it.
    pub prepared: Option<Result<PreparedMaterial, String>>,
}

/// The worker thread and its channels.
pub struct CompileWorker {
    jobs: Option<mpsc::Sender<Job>>,
    results: mpsc::Receiver<Compiled>,
    thread: Option<JoinHandle<()>>,
    /// The newest revision sent: results tagged otherwise are stale.
    requested: Option<u64>,
    /// A job sent and no current result back yet.
    pending: bool,
}

impl CompileWorker {
    /// Starts the worker. With a `builder`, it builds pipelines for that renderer too; `wake`
    /// runs after each result (the app's `request_repaint`).
    pub fn start(
        builder: Option<MaterialBuilder>,
        delay: Duration,
        wake: Box<dyn Fn() + Send>,
    ) -> CompileWorker {
        let (job_tx, job_rx) = mpsc::channel::<Job>();
        let (res_tx, res_rx) = mpsc::channel::<Compiled>();
        let thread = std::thread::Builder::new()
            .name("matgraph compile".into())
            .spawn(move || {
                background();
                let mut builder = builder;
                while let Some(job) = next_job(&job_rx, delay) {
                    let compiled = compile(&job, builder.as_mut());
                    if res_tx.send(compiled).is_err() {
                        return;
                    }
                    wake();
                }
            })
            .ok();
        CompileWorker {
            jobs: Some(job_tx),
            results: res_rx,
            thread,
            requested: None,
            pending: false,
        }
    }

    /// Asks for a compile of `job` (replacing any job not started yet).
    pub fn request(&mut self, job: Job) {
        self.requested = Some(job.revision);
        self.pending = true;
        if let Some(tx) = &self.jobs {
            // A send fails only when the worker is gone (it panicked): nothing to do but stay
            // on the last good preview.
            let _ = tx.send(job);
        }
    }

    /// The newest current result, if one came; stale ones are dropped.
    pub fn poll(&mut self) -> Option<Compiled> {
        let mut newest = None;
        while let Ok(c) = self.results.try_recv() {
            if Some(c.revision) == self.requested {
                self.pending = false;
                newest = Some(c);
            }
        }
        newest
    }

    /// A compile of the newest request is still to come.
    pub fn busy(&self) -> bool {
        self.pending
    }

    /// Waits (up to `timeout`) for the current result: for tests and the headless runner.
    pub fn wait(&mut self, timeout: Duration) -> Option<Compiled> {
        let deadline = Instant::now() + timeout;
        loop {
            let left = deadline.checked_duration_since(Instant::now())?;
            match self.results.recv_timeout(left) {
                Ok(c) if Some(c.revision) == self.requested => {
                    self.pending = false;
                    return Some(c);
                }
                Ok(_) => {}
                Err(_) => return None,
            }
        }
    }
}

impl Drop for CompileWorker {
    fn drop(&mut self) {
        self.jobs = None;
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// The next job to compile: waits for one, then until none newer came for `delay` (unless the
/// newest is urgent). `None` when the UI side is gone.
fn next_job(jobs: &mpsc::Receiver<Job>, delay: Duration) -> Option<Job> {
    let mut job = jobs.recv().ok()?;
    let mut deadline = Instant::now() + delay;
    loop {
        while let Ok(newer) = jobs.try_recv() {
            job = newer;
            deadline = Instant::now() + delay;
        }
        if job.urgent {
            return Some(job);
        }
        let Some(left) = deadline.checked_duration_since(Instant::now()) else {
            return Some(job);
        };
        match jobs.recv_timeout(left) {
            Ok(newer) => {
                job = newer;
                deadline = Instant::now() + delay;
            }
            Err(RecvTimeoutError::Timeout) => return Some(job),
            Err(RecvTimeoutError::Disconnected) => return None,
        }
    }
}

/// Check, codegen, texture loading and pipeline creation of one job.
pub fn compile(job: &Job, builder: Option<&mut MaterialBuilder>) -> Compiled {
    let start = Instant::now();
    // The preview's light is directional (`panels/preview.rs`): the module is built for it, as
    // `matgraph render` builds for its scene's light.
    let settings = matgraph_graph::Settings {
        light: matgraph_graph::LightKind::Directional,
    };
    // Subgraph paths are relative to the material's folder.
    let place = matgraph_graph::check::Place::in_folder(&job.base);
    let (material, mut diagnostics) = matgraph_graph::compile_at(&job.text, &place, &settings);
    let output = material.and_then(|material| {
        let options = Options {
            shader_f16: builder.as_ref().is_some_and(|b| b.shader_f16()),
            precision: job.precision,
            ..Default::default()
        };
        let shader = match matgraph_codegen::generate(&material, &options) {
            Ok(s) => s,
            Err(mut e) => {
                e.locate(material.spans());
                diagnostics.extend(e);
                return None;
            }
        };
        let mut textures = Textures::with_sky();
        let mut d = textures.load_defaults(&material, &job.base);
        d.locate(material.spans());
        diagnostics.extend(d);
        let prepared = builder.map(|b| {
            b.build(&material, &shader, &textures)
                .map_err(|e| e.to_string())
        });
        Some(Output {
            material,
            shader,
            textures,
            prepared,
        })
    });
    Compiled {
        revision: job.revision,
        precision: job.precision,
        diagnostics,
        output,
        took: start.elapsed(),
    }
}

/// Lowers the calling thread's scheduling priority (nice 10; on Linux nice is per thread), so
/// that compiling, pipeline creation (on a software adapter: LLVM on the CPU) and thumbnails
/// take what the UI thread leaves on a machine with few cores, and the frame stays smooth.
pub(crate) fn background() {
    #[cfg(target_os = "linux")]
    // SAFETY: setpriority reads only its arguments; `who = 0` is the calling thread.
    unsafe {
        let _ = libc::setpriority(libc::PRIO_PROCESS, 0, 10);
    }
}
