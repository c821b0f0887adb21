//! What a top-down projection is asked for: its parameters
//! ([`RefineParams`], with the one place of their defaults) and the
//! progress observer.

/// How ProjectKernel subdivides a pair that is not smooth enough.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Split {
    /// All child pairs, as in the paper's pseudocode.
    Both,
    /// Only the larger node, as in HR.
    Larger,
}

/// Which smoothness test decides.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Oracle {
    /// Interpolation error of the kernel samples (§7.3).
    Kernel,
    /// The kernel oracle's samples aimed at the receiver's error: the
    /// misfit of what the source's mean sends (`OracleMeasure::transfer`),
    /// weighted by max|B_q|, plus the kernel misfit weighted by the
    /// source's variation over q (docs/DESIGN.md, "The transfer oracle").
    Transfer,
    /// Size over distance, as in the original HR.
    Geometric,
}

impl Oracle {
    /// Every oracle, in the order the command line lists them.
    pub const ALL: [Oracle; 3] = [Oracle::Kernel, Oracle::Transfer, Oracle::Geometric];

    /// The name the command line and stats.json use (`kernel`, `transfer`,
    /// `geometric`).
    pub fn name(self) -> &'static str {
        match self {
            Oracle::Kernel => "kernel",
            Oracle::Transfer => "transfer",
            Oracle::Geometric => "geometric",
        }
    }

    /// The oracle named `name` ([`Oracle::name`]), or None.
    pub fn from_name(name: &str) -> Option<Oracle> {
        Oracle::ALL.into_iter().find(|o| o.name() == name)
    }
}

/// Whether a 3D solve clusters its surfaces (`--clusters`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ClusterMode {
    On,
    Off,
    /// On for scenes of more than [`ClusterMode::AUTO_SURFACES`] surfaces.
    #[default]
    Auto,
}

impl ClusterMode {
    /// `auto` clusters scenes of more surfaces than this; smaller scenes
    /// keep the outputs they had before clustering.
    pub const AUTO_SURFACES: usize = 64;

    /// Whether a scene of `surfaces` surfaces is clustered.
    pub fn clusters(self, surfaces: usize) -> bool {
        match self {
            ClusterMode::On => true,
            ClusterMode::Off => false,
            ClusterMode::Auto => surfaces > Self::AUTO_SURFACES,
        }
    }
}

/// Parameters of top-down refinement.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct RefineParams {
    pub eps: f64,
    pub max_level: u8,
    pub split: Split,
    pub oracle: Oracle,
    /// Refine–solve passes at most (brightness refinement).
    pub max_passes: usize,
    /// A cap on the links (memory): refinement then runs from one queue
    /// ordered by δ and stops cleanly when the next split would exceed it.
    pub max_links: Option<usize>,
    /// Smallest element area refinement makes (world units; 0: none): a
    /// node whose children would be smaller is not split, whatever its
    /// level. With a deep `max_level`, refinement then goes as deep as the
    /// oracle asks, down to this size (`wavrad solve --max-level auto`).
    #[serde(skip_serializing_if = "is_zero")]
    pub min_area: f64,
    /// Build a cluster hierarchy over the surfaces and start refinement
    /// from the root cluster with itself (worlds that give node bounds;
    /// [`super::cluster`]). Off: every surface pair is a root pair.
    #[serde(skip_serializing_if = "is_false")]
    pub clusters: bool,
}

fn is_false(b: &bool) -> bool {
    !*b
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl RefineParams {
    /// The default tolerance eps.
    pub const DEFAULT_EPS: f64 = crate::defaults::EPS;
    /// The default finest level L.
    pub const DEFAULT_MAX_LEVEL: u8 = 8;
    /// The default number of refine–solve passes at most.
    pub const DEFAULT_MAX_PASSES: usize = 8;

    /// Refinement to `eps` down to level `max_level`, every other parameter
    /// its default: both children split, the kernel oracle,
    /// [`RefineParams::DEFAULT_MAX_PASSES`] passes, no link cap.
    pub fn new(eps: f64, max_level: u8) -> RefineParams {
        RefineParams {
            eps,
            max_level,
            split: Split::Both,
            oracle: Oracle::Kernel,
            max_passes: Self::DEFAULT_MAX_PASSES,
            max_links: None,
            min_area: 0.0,
            clusters: false,
        }
    }
}

impl Default for RefineParams {
    fn default() -> Self {
        RefineParams::new(Self::DEFAULT_EPS, Self::DEFAULT_MAX_LEVEL)
    }
}

/// Progress of a long refine + solve, for progress bars. Methods are called
/// from worker threads; the default does nothing.
pub trait Observer: Sync {
    /// A refinement pass begins over `surfaces` receiver surfaces.
    fn pass_started(&self, _pass: usize, _surfaces: usize) {}
    /// One receiver surface of the current pass is refined.
    fn surface_refined(&self) {}
    /// The current pass's cluster phase has looked at `pairs` pairs with a
    /// cluster end so far (called once per level of pairs).
    fn clustering(&self, _pass: usize, _pairs: usize) {}
    /// The pass's links are built; channel `channel` of `channels` is solving.
    fn solving(&self, _pass: usize, _links: usize, _channel: usize, _channels: usize) {}
}

/// An observer that ignores everything.
pub struct Silent;
impl Observer for Silent {}
