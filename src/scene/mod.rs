//! The checked scene: every name resolved, every number in SI and in range.
//! Spans are kept so that errors found while building still point at the file.

use crate::diag::Span;
use crate::model::contacts::BreakMode;
use crate::model::energy::Term;
use crate::model::DiskField;

mod boundary;
mod damping;
mod motion;
pub use boundary::{Boundary, InputMotion, KindSpec};
pub use damping::{ConstantQ, Damping, Rayleigh, MECHANISMS};
pub use motion::Motion;

#[derive(Clone, Debug, PartialEq)]
pub enum ParamValue {
    Number(f64),
    Text(String),
}

impl std::fmt::Display for ParamValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ParamValue::Number(v) => write!(f, "{v}"),
            ParamValue::Text(s) => f.write_str(s),
        }
    }
}

#[derive(Clone, Debug)]
pub struct BondSpec {
    pub e_b: f64,
    pub kappa: f64,
    pub radius_mult: f64,
    /// The bonds' mean tensile strength (infinite: none).
    pub tensile_strength: f64,
    /// The bonds' mean shear strength, or their cohesion `c` where
    /// `tan_phi` is not zero (Mohr-Coulomb: `c + sigma tan phi` on the
    /// bond's normal stress, compression positive); infinite: none.
    pub shear_strength: f64,
    /// How each bond's tensile and shear strength (or cohesion) scatter
    /// about the values above, drawn per bond from its pack's seed.
    pub tensile_scatter: Scatter,
    pub shear_scatter: Scatter,
    /// `tan phi` of the bonds' friction angle (zero: none).
    pub tan_phi: f64,
}

/// How a strength scatters from bond to bond.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scatter {
    /// Every bond the value.
    None,
    /// Normal about the value (its mean), of this standard deviation.
    Normal(f64),
    /// Weibull of this modulus, the value its scale (the strength 63 % of
    /// the bonds fall below).
    Weibull(f64),
}

impl BondSpec {
    /// Whether a bond of it can break.
    pub fn breakable(&self) -> bool {
        self.tensile_strength.is_finite() || self.shear_strength.is_finite()
    }
}

#[derive(Clone, Debug)]
pub enum Density {
    /// Mass per area of the packed region (the paper's rho).
    Bulk(f64),
    /// Density of the disk material.
    Disk(f64),
}

#[derive(Clone, Debug)]
pub struct Material {
    pub name: String,
    pub density: Density,
    pub e_c: f64,
    pub kappa: f64,
    pub friction: f64,
    pub bond: Option<BondSpec>,
    /// Declared material damping (none: the material is elastic).
    pub damping: Option<Damping>,
    pub span: Span,
}

impl Material {
    /// The density a boundary takes by default: the bulk density, or a
    /// lattice's for a disk density (`disk_density * pi / 4`).
    pub fn nominal_density(&self) -> f64 {
        match self.density {
            Density::Bulk(r) => r,
            Density::Disk(r) => r * std::f64::consts::FRAC_PI_4,
        }
    }
    /// Eq. 11's P and S speeds at bulk density `rho`: `sqrt((E_c + E_b) /
    /// rho)` and `sqrt((E_c / kappa + E_b / kappa_b) / rho)` (E_b = 0
    /// without a bond).
    pub fn eq11_speeds(&self, rho: f64) -> (f64, f64) {
        let (eb, kb) = self.bond.as_ref().map(|b| (b.e_b, b.kappa)).unwrap_or((0.0, 1.0));
        (((self.e_c + eb) / rho).sqrt(), ((self.e_c / self.kappa + eb / kb) / rho).sqrt())
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pattern {
    A,
    B,
    C,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Side {
    Left,
    Right,
    Bottom,
    Top,
}

impl Side {
    pub const ALL: [Side; 4] = [Side::Left, Side::Right, Side::Bottom, Side::Top];
    pub fn name(self) -> &'static str {
        match self {
            Side::Left => "left",
            Side::Right => "right",
            Side::Bottom => "bottom",
            Side::Top => "top",
        }
    }
    pub fn parse(s: &str) -> Option<Side> {
        Side::ALL.into_iter().find(|x| x.name() == s)
    }
    /// Outward normal.
    pub fn normal(self) -> [f64; 2] {
        match self {
            Side::Left => [-1.0, 0.0],
            Side::Right => [1.0, 0.0],
            Side::Bottom => [0.0, -1.0],
            Side::Top => [0.0, 1.0],
        }
    }
    /// 0 when the normal is along x, 1 when along y.
    pub fn normal_axis(self) -> usize {
        match self {
            Side::Left | Side::Right => 0,
            Side::Bottom | Side::Top => 1,
        }
    }
    /// An input's vector from its components along the inward normal and
    /// along the side: the tangential direction is +x on the bottom and
    /// top sides and +y on the left and right, so a positive shear input
    /// moves the ground the same way whichever side carries it.
    pub fn input_frame(self, normal: f64, tangential: f64) -> [f64; 2] {
        let inward = self.normal().map(|c| -c);
        let tangent = if self.normal_axis() == 1 { [1.0, 0.0] } else { [0.0, 1.0] };
        [normal * inward[0] + tangential * tangent[0], normal * inward[1] + tangential * tangent[1]]
    }
    /// A per-axis coefficient (x, y) from its normal and tangential values.
    pub fn by_axis(self, normal: f64, tangential: f64) -> [f64; 2] {
        if self.normal_axis() == 0 {
            [normal, tangential]
        } else {
            [tangential, normal]
        }
    }
}

#[derive(Clone, Debug)]
pub struct Hole {
    pub x: f64,
    pub y: f64,
    pub radius: f64,
}

#[derive(Clone, Debug)]
pub struct Pack {
    pub name: String,
    pub material: usize,
    pub pattern: Pattern,
    /// x0, y0, x1, y1.
    pub region: [f64; 4],
    pub radius: f64,
    /// Pattern A centre spacing (default 2 radius: touching).
    pub spacing: f64,
    pub r_min: f64,
    pub lambda: f64,
    pub seed: u64,
    pub brick: [f64; 2],
    /// Where the pbrick tiling starts (a brick's lower-left corner): the
    /// box's lower-left corner unless given, so packs that share it are
    /// the same disks where they overlap.
    pub origin: [f64; 2],
    pub rows: Vec<Side>,
    pub row_radius: f64,
    /// Bottom and top rows laid in whole steps from the tiling's origin, a
    /// whole number of row disks to a brick (`tiled_rows = true`): the same
    /// row disks in every pack of the same tiling, however wide.
    pub tiled_rows: bool,
    pub holes: Vec<Hole>,
    /// A disk-shaped pack: only the box's disks whose centres lie in it.
    pub within: Option<Hole>,
    /// Periodic along x, y: the model repeats with the pack's period.
    pub periodic: [bool; 2],
    pub bonds: bool,
    pub bond_gap: f64,
    /// The bond across an interface between two of its materials.
    pub interface: InterfaceBond,
    /// Packs (by index) this one is bonded to where their disks touch.
    pub bonded_to: Vec<usize>,
    pub span: Span,
}

/// The pack of `packs` whose box reaches `side` along the longest stretch
/// of it (ties: the first).
/// Where the packs end on `side`: the outermost of their boxes' edges.
pub fn side_edge(packs: &[Pack], side: Side) -> f64 {
    let axis = side.normal_axis();
    if side.normal()[axis] > 0.0 {
        packs.iter().map(|p| p.region[axis + 2]).fold(f64::NEG_INFINITY, f64::max)
    } else {
        packs.iter().map(|p| p.region[axis]).fold(f64::INFINITY, f64::min)
    }
}

pub fn pack_of_side(packs: &[Pack], side: Side) -> usize {
    let axis = side.normal_axis();
    let outward = side.normal()[axis] > 0.0;
    let edge = |p: &Pack| if outward { p.region[axis + 2] } else { p.region[axis] };
    let extreme = packs.iter().map(edge).fold(f64::NAN, |a, b| if outward { a.max(b) } else { a.min(b) });
    let along = 1 - axis;
    let mut best = 0;
    for (k, p) in packs.iter().enumerate() {
        let len = |p: &Pack| p.region[along + 2] - p.region[along];
        if (edge(p) - extreme).abs() <= 1e-9 * extreme.abs().max(1.0) && (edge(&packs[best]) != extreme || len(p) > len(&packs[best])) {
            best = k;
        }
    }
    best
}

/// Where a region's material applies: disk centres inside a box, or
/// below or above a polyline (x increasing; beyond its ends it extends
/// level).
#[derive(Clone, Debug, PartialEq)]
pub enum RegionShape {
    Box([f64; 4]),
    Below(Vec<[f64; 2]>),
    Above(Vec<[f64; 2]>),
}

impl RegionShape {
    pub fn contains(&self, x: f64, y: f64) -> bool {
        match self {
            RegionShape::Box(b) => x >= b[0] && x <= b[2] && y >= b[1] && y <= b[3],
            RegionShape::Below(line) => y < polyline_at(line, x),
            RegionShape::Above(line) => y > polyline_at(line, x),
        }
    }
}

/// The polyline's height at `x` (linear between its points, level beyond).
fn polyline_at(line: &[[f64; 2]], x: f64) -> f64 {
    let k = line.partition_point(|p| p[0] < x);
    if k == 0 {
        return line[0][1];
    }
    if k == line.len() {
        return line[k - 1][1];
    }
    let (a, b) = (line[k - 1], line[k]);
    a[1] + (b[1] - a[1]) * (x - a[0]) / (b[0] - a[0])
}

/// A material assigned to the disks of a pack (or of every pack) whose
/// centres lie in `shape`: layers, lenses, a weathered zone. Later regions
/// win where regions overlap.
#[derive(Clone, Debug)]
pub struct Region {
    pub name: String,
    pub material: usize,
    pub shape: RegionShape,
    /// The pack it applies to (`None`: every pack).
    pub pack: Option<usize>,
    pub span: Span,
}

/// Which bond joins two disks of different materials (a layer interface).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InterfaceBond {
    /// The bond of the material with the lower bond modulus (E_b).
    Weaker,
    Stronger,
}

#[derive(Clone, Debug)]
pub enum Selector {
    All,
    Side(Side),
    Box([f64; 4]),
    Nearest([f64; 2]),
}

#[derive(Clone, Debug)]
pub struct Group {
    pub name: String,
    pub selector: Selector,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub enum WaveShape {
    /// Eq. 12: 0.5 M (1 - cos(2 pi t / T)) for t <= T.
    RaisedCosine {
        peak: f64,
        period: f64,
    },
    /// Eq. 19: amplitude times the Lamb pulse f(t/T).
    Lamb {
        amplitude: f64,
        period: f64,
    },
    /// Linear interpolation in a (t, value) table; zero outside.
    Table {
        t: Vec<f64>,
        v: Vec<f64>,
    },
    Constant(f64),
    /// Ricker wavelet of peak frequency `frequency`, centred at 1.2 / f0
    /// (so it starts from rest): a broadband input.
    Ricker {
        peak: f64,
        frequency: f64,
    },
    /// A ground motion given as data (`record(...)`, or a `wave` block's
    /// `data`): its velocity is the wave.
    Motion(Motion),
}

#[derive(Clone, Debug)]
pub struct Wave {
    pub name: String,
    pub shape: WaveShape,
    pub delay: f64,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dof {
    X,
    Y,
    Rotation,
}

#[derive(Clone, Debug)]
pub struct Fix {
    pub group: usize,
    pub dofs: Vec<Dof>,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DriveKind {
    Velocity,
    Force,
}

#[derive(Clone, Debug)]
pub struct Drive {
    pub kind: DriveKind,
    pub group: usize,
    /// Wave per axis (x, y).
    pub waves: [Option<usize>; 2],
    /// Force only: split the wave's value over the group's disks.
    pub split: bool,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// A disk field: `vx`, `vy`, `ux`, `uy`, `fx`, `fy` or `spin`.
    Disk(DiskField),
    Kinetic,
    Strain,
    Energy,
    /// Acceleration: the velocity's change over the step just taken (the
    /// integrator's own update, every force and dashpot in it).
    Ax,
    Ay,
    /// One term of the energy budget's books (`model::energy`).
    Book(Term),
    /// The work every input did.
    Input,
    /// The books' balance: input minus the kinetic and strain energy
    /// gained minus what every way out took.
    Balance,
    /// How many bonds have broken in the dynamic stage (in this mode; any
    /// mode: `None`), of the whole model or with a disk in a group.
    Cracks(Option<BreakMode>),
}

impl Quantity {
    pub const ALL: [Quantity; 28] = {
        use DiskField::*;
        use Quantity::*;
        [
            Disk(Vx),
            Disk(Vy),
            Disk(Ux),
            Disk(Uy),
            Disk(Fx),
            Disk(Fy),
            Disk(Spin),
            Kinetic,
            Strain,
            Energy,
            Ax,
            Ay,
            Book(Term::Drives),
            Book(Term::Inputs),
            Book(Term::Loads),
            Book(Term::Gravity),
            Book(Term::Absorbed),
            Book(Term::Springs),
            Book(Term::Layers),
            Book(Term::Damped),
            Book(Term::Local),
            Book(Term::Friction),
            Book(Term::Broken),
            Input,
            Balance,
            Cracks(None),
            Cracks(Some(BreakMode::Tension)),
            Cracks(Some(BreakMode::Shear)),
        ]
    };
    /// The words, in the order of [`Quantity::ALL`].
    pub const NAMES: &'static [&'static str] = &{
        let mut names = [""; 28];
        let mut k = 0;
        while k < 28 {
            names[k] = Self::ALL[k].name();
            k += 1;
        }
        names
    };
    pub fn parse(s: &str) -> Option<Quantity> {
        Self::ALL.into_iter().find(|q| q.name() == s)
    }
    /// The disk field a per-disk quantity is.
    pub const fn disk_field(self) -> Option<DiskField> {
        match self {
            Quantity::Disk(f) => Some(f),
            _ => None,
        }
    }
    pub const fn name(self) -> &'static str {
        match self {
            Quantity::Disk(f) => f.name(),
            Quantity::Kinetic => "kinetic",
            Quantity::Strain => "strain",
            Quantity::Energy => "energy",
            Quantity::Ax => "ax",
            Quantity::Ay => "ay",
            Quantity::Book(t) => t.name(),
            Quantity::Input => "input",
            Quantity::Balance => "balance",
            Quantity::Cracks(None) => "cracks",
            Quantity::Cracks(Some(BreakMode::Tension)) => "cracks_tension",
            Quantity::Cracks(Some(BreakMode::Shear)) => "cracks_shear",
        }
    }
    /// A whole-model quantity (no disk or group).
    pub fn is_energy(self) -> bool {
        matches!(self, Quantity::Kinetic | Quantity::Strain | Quantity::Energy) || self.is_budget()
    }
    /// One the energy budget's books give: recording it makes the run keep books.
    pub fn is_budget(self) -> bool {
        matches!(self, Quantity::Book(_) | Quantity::Input | Quantity::Balance)
    }
}

#[derive(Clone, Debug)]
pub enum MonitorTarget {
    Point([f64; 2]),
    Group(usize),
    Global,
    /// The outcrop motion of a side's input (twice its incident wave):
    /// what the input would do to the ground's free surface, the
    /// reference of a site's amplification.
    Outcrop(Side),
}

#[derive(Clone, Debug)]
pub struct Monitor {
    pub name: String,
    pub target: MonitorTarget,
    pub record: Vec<Quantity>,
    pub every: u64,
    /// Also keep each group disk's peak |value| (e.g. along a boundary).
    pub per_disk_peaks: bool,
    pub span: Span,
}

/// When a `snapshot` block takes its snapshots.
#[derive(Clone, Debug, PartialEq)]
pub enum SnapshotTimes {
    /// At t = 0, every, 2 every, ... up to the run's end.
    Every(f64),
    /// At these times (increasing).
    At(Vec<f64>),
}

impl SnapshotTimes {
    /// The `k`-th snapshot time, if there is one.
    pub fn time(&self, k: usize) -> Option<f64> {
        match self {
            SnapshotTimes::Every(e) => Some(k as f64 * e),
            SnapshotTimes::At(ts) => ts.get(k).copied(),
        }
    }
}

/// A `snapshot` block: the disks' fields for ParaView at given times.
#[derive(Clone, Debug)]
pub struct Snapshot {
    pub times: SnapshotTimes,
    pub fields: Vec<Quantity>,
    /// Also the intact bonds as lines with their force (`bonds = true`).
    pub bonds: bool,
    /// Also the cracks so far as lines, with their time and mode (`cracks = true`).
    pub cracks: bool,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub struct StaticStage {
    pub max_steps: u64,
    pub damping: f64,
    pub ratio: f64,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub enum TimeStep {
    /// `safety` times the model's critical step (physics::critical_step).
    Auto {
        safety: f64,
    },
    /// `safety` times the per-disk bound `min sqrt(m / sum k)`
    /// (physics::timestep), the estimate used before the critical step.
    Bound {
        safety: f64,
    },
    Fixed {
        dt: f64,
        force: bool,
    },
}

#[derive(Clone, Debug)]
pub struct Run {
    pub duration: f64,
    pub dt: TimeStep,
    pub damping: f64,
    pub skin: Option<f64>,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CallbackAt {
    /// Every `every` steps, after the forces and before the velocity update.
    Step,
    /// Once before the first dynamic step.
    Start,
    /// Once when the static stage has ended (before `start`).
    StaticEnd,
    /// Once after the last step.
    End,
}

/// A callback's wall-clock guard on script time per call, seconds, by
/// default (and a script's, `demwave script --timeout`).
pub const DEFAULT_TIMEOUT_SECONDS: f64 = 5.0;

#[derive(Clone, Debug)]
pub struct Callback {
    pub name: String,
    /// Resolved against the scene's folder.
    pub script: std::path::PathBuf,
    pub function: String,
    pub at: CallbackAt,
    pub every: u64,
    /// Wall-clock guard per call, seconds.
    pub timeout: f64,
    pub span: Span,
}

/// The default limit: about 20 GB of model at the ~400 B a disk measured
/// (docs/performance.md; assembly::size estimates it), which fits this
/// 24 GiB machine with room.
pub const DEFAULT_MAX_DISKS: u64 = 50_000_000;

/// Most steps a stage may take: 1e10 steps of even a 10 000-disk model
/// would run for months here; past it a step count is a mistake (a
/// duration in ms written as s, a time step near zero).
pub const MAX_STEPS: f64 = 1e10;

/// Most bytes a run's snapshots may write, estimated before the run from
/// their count, the disks, bonds and fields: 16 GiB (a 1 000 000-disk
/// model's snapshot of two fields is about 105 MB, so about 160 of them).
pub const DEFAULT_MAX_OUTPUT_BYTES: u64 = 16 << 30;

/// Limits that a run may raise from the command line (`--max-disks`,
/// `--max-output`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    pub max_disks: u64,
    pub max_output_bytes: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits { max_disks: DEFAULT_MAX_DISKS, max_output_bytes: DEFAULT_MAX_OUTPUT_BYTES }
    }
}

#[derive(Clone, Debug)]
pub struct Scene {
    pub path: String,
    pub text: String,
    pub params: Vec<(String, ParamValue)>,
    /// Each param's SI unit (`m/s`), empty for a pure number or text.
    pub param_units: Vec<String>,
    pub materials: Vec<Material>,
    pub packs: Vec<Pack>,
    /// Materials by region inside the packs, in declaration order.
    pub regions: Vec<Region>,
    pub groups: Vec<Group>,
    pub waves: Vec<Wave>,
    pub fixes: Vec<Fix>,
    pub drives: Vec<Drive>,
    pub boundaries: Vec<Boundary>,
    pub monitors: Vec<Monitor>,
    pub gravity: Option<[f64; 2]>,
    pub static_stage: Option<StaticStage>,
    pub snapshot: Option<Snapshot>,
    /// `checkpoint { every = T }`: simulated time between checkpoints.
    pub checkpoint_every: Option<f64>,
    /// The `--set` values the scene was checked with (a checkpoint keeps
    /// them, to build the same scene again at resume).
    pub overrides: Vec<(String, String)>,
    pub callbacks: Vec<Callback>,
    pub run: Run,
    /// How big a model may be built (`--max-disks`), checked before any
    /// allocation (assembly::size).
    pub limits: Limits,
}

impl Scene {
    /// The pack whose box reaches `side` along the longest stretch of it
    /// (the one the side's boundary disks mostly belong to).
    pub fn pack_of_side(&self, side: Side) -> usize {
        pack_of_side(&self.packs, side)
    }

    pub fn group_index(&self, name: &str) -> Option<usize> {
        self.groups.iter().position(|g| g.name == name)
    }
    pub fn stem(&self) -> String {
        std::path::Path::new(&self.path).file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "scene".into())
    }
}
