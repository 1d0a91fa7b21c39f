//! What every session of the server shares: the configuration it started with and the concept
//! library, which teaching replaces.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, RwLock};

use srem_plan::{Library, Scene};

/// What the server needs, shared by every session.
#[derive(Debug, Clone)]
pub struct ServeConfig {
    /// The concept library.
    pub library: Library,
    /// The library folder that teaching writes into; `None` turns teaching off.
    pub library_dir: Option<PathBuf>,
    /// The scenes folder.
    pub scenes_dir: PathBuf,
    /// Serve `web/` from here instead of the embedded copy.
    pub web_dir: Option<PathBuf>,
    /// The scene a new tab starts on.
    pub default_scene: Scene,
    /// Who may connect: the token and the origins allowed besides the server's own.
    pub access: super::guard::Access,
    /// Plans, landscapes and samples running at once across every tab (the cores given);
    /// executions, recordings and trainings have slots of their own (`jobs::JobSlots`).
    pub plan_slots: usize,
    /// The real (or fake) arm every tab shares (`--arm`), if any.
    pub arm: Option<Arc<super::arm::ArmHub>>,
}

impl ServeConfig {
    /// A configuration with the embedded default scene.
    pub fn new(library: Library, scenes_dir: PathBuf) -> anyhow::Result<Self> {
        let default_scene = crate::files::default_scene()?;
        Ok(ServeConfig {
            library,
            library_dir: None,
            scenes_dir,
            web_dir: None,
            default_scene,
            access: super::guard::Access::default(),
            plan_slots: std::thread::available_parallelism().map_or(1, |n| n.get()),
            arm: None,
        })
    }
}

/// What every session shares: the configuration and the library, which teaching replaces.
#[derive(Debug)]
pub struct Shared {
    /// The configuration the server started with.
    pub config: ServeConfig,
    library: RwLock<Arc<Library>>,
    /// Held while the library folder is being changed, so changes never interleave.
    pub(crate) library_write: Mutex<()>,
    /// Told whenever the library changes, so every tab can refresh its concept list.
    pub(crate) library_changed: tokio::sync::broadcast::Sender<()>,
    /// The job slots of every tab, one set per kind of job (`jobs::JobKind`).
    pub(crate) jobs: super::jobs::JobSlots,
}

impl Shared {
    pub(crate) fn new(config: ServeConfig) -> Self {
        let library = RwLock::new(Arc::new(config.library.clone()));
        let jobs = super::jobs::JobSlots::new(config.plan_slots);
        Shared {
            config,
            library,
            library_write: Mutex::new(()),
            library_changed: tokio::sync::broadcast::channel(16).0,
            jobs,
        }
    }

    /// The library as it is now.
    pub fn library(&self) -> Arc<Library> {
        self.library
            .read()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .clone()
    }

    /// Reads the library folder again and makes it the library every session plans with.
    pub(crate) fn reload_library(&self, dir: &Path) -> anyhow::Result<()> {
        let library = crate::library_files::load_library(Some(dir))?;
        *self.library.write().unwrap_or_else(std::sync::PoisonError::into_inner) = Arc::new(library);
        // No tab listening is fine.
        self.library_changed.send(()).ok();
        Ok(())
    }
}

/// The router's state: what every session shares.
pub(crate) type AppState = Arc<Shared>;
