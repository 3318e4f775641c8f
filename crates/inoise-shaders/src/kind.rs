//! What a module is, as typed values: the vocabulary of the kernel catalogue
//! (`glsl/kernels/catalogue.toml`). The catalogue names every module once and gives each a
//! [`Kind`] (what it computes in terms of the reference, and so how its points arrive and its
//! results leave), a [`Tables`] source, a [`Check`] and whether `inoise bench` times it.
//! `cargo xtask shaders` verifies each entry against the module's reflected interface, so
//! these values are facts about the SPIR-V, not labels inferred from names.

/// What a module computes and how its points arrive (`docs/SPEC.md` §12).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "snake_case"))]
pub enum Kind {
    /// Points of [`PointFn::dimension`] coordinates (as `vec4`, 16 bytes: [`Point`]) at
    /// binding 0, results at binding 1.
    Point(PointFn),
    /// Cell + fraction points (`ivec4` + `vec4`, 32 bytes) at binding 0.
    Cell(CellFn),
    /// No input: the kernel walks a grid given by its push constants (an image).
    Grid(GridFn),
    /// No input: one of the paper's figures, pixel by pixel.
    Figure(Figure),
    /// The point interface, but not Perlin's function: timed next to the others, never checked.
    Peer,
}

/// The reference function of a [`Kind::Point`] kernel (methods of `inoise::Noise`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "snake_case"))]
pub enum PointFn {
    /// `noise`: Improved Noise, corner gradients from `hash & 15`.
    Noise,
    /// `noise_expanded`: the same function through the expanded table GP (paper §4).
    NoiseExpanded,
    /// `noise_grad`: value and analytic gradient.
    NoiseGrad,
    /// `noise` of `Noise::periodic`, the period taken from the push constants.
    NoisePeriodic,
    /// `classic`: Perlin's 1985 noise.
    Classic,
    /// `classic_grad`: classic noise with its gradient.
    ClassicGrad,
    /// `noise2`: 2-D Improved Noise at the point's (x, y) (`docs/SPEC.md` §14).
    Noise2,
    /// `noise2_grad`: 2-D noise and its gradient, three floats a point (value, d/dx, d/dy).
    Noise2Grad,
}

/// A point as binding 0 carries it (a `vec4`): the first [`PointFn::dimension`] components
/// are the coordinates; the kernel does not read the rest (they may hold anything).
pub type Point = [f32; 4];

// Every point function's coordinates fit binding 0's `vec4`.
const _: () = assert!(*PointFn::DIMENSIONS.end() <= 4);

impl PointFn {
    /// Every point function, in catalogue order.
    pub const ALL: [PointFn; 8] = [
        PointFn::Noise,
        PointFn::NoiseExpanded,
        PointFn::NoiseGrad,
        PointFn::NoisePeriodic,
        PointFn::Classic,
        PointFn::ClassicGrad,
        PointFn::Noise2,
        PointFn::Noise2Grad,
    ];

    /// The dimensions of the point functions, the fewest to the most coordinates.
    pub const DIMENSIONS: core::ops::RangeInclusive<usize> = {
        let (mut lo, mut hi, mut i) = (usize::MAX, 0, 0);
        while i < PointFn::ALL.len() {
            let d = PointFn::ALL[i].dimension();
            lo = if d < lo { d } else { lo };
            hi = if d > hi { d } else { hi };
            i += 1;
        }
        lo..=hi
    };

    /// How many coordinates a point has: 2 (x, y) or 3 (x, y, z). Binding 0 holds a `vec4`
    /// whatever the dimension; the components past it are 0.
    pub const fn dimension(self) -> usize {
        match self {
            PointFn::Noise2 | PointFn::Noise2Grad => 2,
            _ => 3,
        }
    }

    /// Floats written per point at binding 1: the value, and with a gradient its
    /// [`dimension`](PointFn::dimension) partial derivatives.
    pub const fn outputs(self) -> usize {
        match self {
            PointFn::NoiseGrad | PointFn::ClassicGrad | PointFn::Noise2Grad => 1 + self.dimension(),
            _ => 1,
        }
    }

    /// The same function of points of `dimension` coordinates, where it has that form: Improved
    /// Noise and its gradient exist in 2 and 3 dimensions (`noise2` is `noise` at z = 0), the
    /// other functions only in their own.
    pub const fn with_dimension(self, dimension: usize) -> Option<PointFn> {
        match (self, dimension) {
            (PointFn::Noise | PointFn::Noise2, 2) => Some(PointFn::Noise2),
            (PointFn::Noise | PointFn::Noise2, 3) => Some(PointFn::Noise),
            (PointFn::NoiseGrad | PointFn::Noise2Grad, 2) => Some(PointFn::Noise2Grad),
            (PointFn::NoiseGrad | PointFn::Noise2Grad, 3) => Some(PointFn::NoiseGrad),
            (f, d) if f.dimension() == d => Some(f),
            _ => None,
        }
    }
}

/// The Rust reference of each point function (`inoise::Noise`'s methods), so that every
/// harness (the CLI, the conformance suite, the WebGPU tests) maps a [`PointFn`] to the same
/// code. `noise` is the configuration the kernel computes with: seeded where it reads a
/// table buffer, and already [`periodic`](inoise::Noise::periodic) for
/// [`PointFn::NoisePeriodic`] (whose reference is then plain `noise`).
#[cfg(feature = "reference")]
impl PointFn {
    /// The function at `p` computed in `T` (`f32`, `f64` or a mirror profile), the first
    /// [`outputs`](PointFn::outputs) components meaningful and the rest 0; the components of
    /// `p` past [`dimension`](PointFn::dimension) are not read. Each variant calls its own
    /// method of `inoise::Noise` (the expanded form `noise_expanded` too).
    pub fn eval<T: inoise::Real>(self, noise: &inoise::Noise, p: [T; 4]) -> [T; 4] {
        let one = |v: T| [v, T::ZERO, T::ZERO, T::ZERO];
        let [x, y, z, _] = p;
        match self {
            PointFn::Noise | PointFn::NoisePeriodic => one(noise.noise([x, y, z])),
            PointFn::NoiseExpanded => one(noise.noise_expanded([x, y, z])),
            PointFn::NoiseGrad => noise.noise_grad([x, y, z]),
            PointFn::Classic => one(noise.classic([x, y, z])),
            PointFn::ClassicGrad => noise.classic_grad([x, y, z]),
            PointFn::Noise2 => one(noise.noise2([x, y])),
            PointFn::Noise2Grad => {
                let [v, dx, dy] = noise.noise2_grad([x, y]);
                [v, dx, dy, T::ZERO]
            }
        }
    }

    /// The function at `p` in the profile `T` (see [`eval`](PointFn::eval)): `f32` is the f32
    /// profile, `inoise::Ftz32` its flush-to-zero mirror, `inoise::Contracted32` the
    /// contracted one.
    pub fn f32_profile<T: inoise::Real + From<f32>>(self, noise: &inoise::Noise, p: Point) -> [f32; 4]
    where
        f32: From<T>,
    {
        self.eval(noise, p.map(T::from)).map(f32::from)
    }

    /// The f64 reference at `p` (the f32 coordinates widened exactly), laid out as
    /// [`eval`](PointFn::eval)'s. The expanded-table form has no f64 walk of its own: it is
    /// the same function, so its reference is `noise`'s.
    pub fn reference64(self, noise: &inoise::Noise, p: Point) -> [f64; 4] {
        let f = if self == PointFn::NoiseExpanded { PointFn::Noise } else { self };
        f.eval(noise, p.map(f64::from))
    }
}

/// The Rust reference of each cell function, as [`PointFn`]'s: `frac` in the profile `T`.
#[cfg(feature = "reference")]
impl CellFn {
    /// The function at `cell + frac` in the profile `T` (see [`PointFn::f32_profile`]).
    pub fn f32_profile<T: inoise::Real + From<f32>>(
        self,
        noise: &inoise::Noise,
        cell: [i32; 3],
        frac: [f32; 3],
    ) -> [f32; 4]
    where
        f32: From<T>,
    {
        let frac = frac.map(T::from);
        match self {
            CellFn::Noise => [f32::from(noise.noise_cell(cell, frac)), 0.0, 0.0, 0.0],
            CellFn::NoiseGrad => noise.noise_cell_grad(cell, frac).map(f32::from),
        }
    }

    /// The f64 reference at `cell + frac`.
    pub fn reference64(self, noise: &inoise::Noise, cell: [i32; 3], frac: [f32; 3]) -> [f64; 4] {
        let w = frac.map(f64::from);
        match self {
            CellFn::Noise => [noise.noise_cell(cell, w), 0.0, 0.0, 0.0],
            CellFn::NoiseGrad => noise.noise_cell_grad(cell, w),
        }
    }
}

/// The reference function of a [`Kind::Cell`] kernel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "snake_case"))]
pub enum CellFn {
    /// `noise_cell`.
    Noise,
    /// `noise_cell_grad`.
    NoiseGrad,
}

/// The reference function of a [`Kind::Grid`] kernel, at each pixel's point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "snake_case"))]
pub enum GridFn {
    /// `noise`.
    Noise,
    /// `noise_expanded`.
    NoiseExpanded,
    /// A fractal sum (fBm, turbulence or ridged) chosen by specialization constants.
    Fractal,
    /// The 2-D fractal sum (`Noise::fractal2`) with frequency (a specialization constant)
    /// and the host's normalising factor (push constant `norm`).
    Fractal2,
    /// The tiling 2-D fractal (`Noise::tiled2`): pixel `first + index` of a `width` wide
    /// image at `(px, py) * scale`, tables from the buffer, `period` and `norm` from the host.
    Tiled2,
    /// The tiling 3-D fractal (`Noise::tiled3`) over a `width x height x depth` volume.
    Tiled3,
}

/// One of the paper's two figures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "snake_case"))]
pub enum Figure {
    /// Figure 1: a noise-bump-mapped superquadric (shaded with `sqrt` and `pow`).
    Fig1,
    /// Figure 2: a high-frequency slice of noise values.
    Fig2,
}

/// Where a module reads its permutation and gradient tables from (`docs/SPEC.md` §11).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "snake_case"))]
pub enum Tables {
    /// Embedded in the module (Perlin's permutation, or none for a peer).
    Embedded,
    /// A storage buffer at set 0, binding 2 (any seeded permutation).
    Buffer,
    /// That buffer, copied by each workgroup into shared-memory pair tables.
    Shared,
}

impl Tables {
    /// Whether the tables come from the buffer at binding 2 (so any permutation can be bound).
    pub const fn buffer(self) -> bool {
        !matches!(self, Tables::Embedded)
    }
}

/// A workgroup size the harness chooses per device: `local_size_x` is the specialization
/// constant `size_id` (GLSL `layout(local_size_x_id = ...)`), whose default (the module's
/// `local_size`, at most 128 invocations: what every Vulkan device runs) is raised towards
/// `preferred`, the largest size measured to be fastest, within the device's limits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct Workgroup {
    /// The `SpecId` of `local_size_x`.
    pub size_id: u16,
    /// The size to run at where the device allows it.
    pub preferred: u32,
}

impl Workgroup {
    /// The size to specialize `local_size_x` to on a device with these limits: `preferred`
    /// clamped to `max_invocations` and `max_size_x`, rounded down to a power of two (so a
    /// workgroup is whole subgroups), and never below `default` (a device that cannot run
    /// the default cannot run the module at all; the harness then reports its limit).
    pub fn size_for(self, default: u32, max_invocations: u32, max_size_x: u32) -> u32 {
        let cap = self.preferred.min(max_invocations).min(max_size_x);
        if cap <= default {
            return default;
        }
        let pow2 = 1u32 << (31 - cap.leading_zeros());
        pow2.max(default)
    }
}

/// How a module is checked against the reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "snake_case"))]
pub enum Check {
    /// Bit for bit against the f32 mirror (zero sign aside), by `inoise check`.
    Exact,
    /// Within a stated bound (it uses operations Vulkan does not round correctly), by
    /// `inoise paper` and its test; `inoise check` leaves it out.
    Bound,
    /// Not at all: a peer has no reference.
    None,
}

/// How the input buffer at binding 0 is laid out, if there is one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Input {
    /// A `vec4` per point ([`Point`]: the coordinates, then components not read): 16 bytes.
    Point,
    /// `ivec4` cell then `vec4` fraction per point: 32 bytes.
    Cell,
    /// No input buffer: the kernel makes its own points.
    None,
}

impl Input {
    /// Bytes per input element (0 without an input buffer).
    pub const fn stride(self) -> u32 {
        match self {
            Input::Point => 16,
            Input::Cell => 32,
            Input::None => 0,
        }
    }
}

/// A push-constant member a kind requires: name and type (as the manifest spells it).
pub type PushMember = (&'static str, &'static str);

const COUNT: &[PushMember] = &[("count", "u32")];
const PERIODIC: &[PushMember] = &[("count", "u32"), ("period", "vec4<i32>")];
const GRID: &[PushMember] = &[
    ("count", "u32"),
    ("width", "u32"),
    ("height", "u32"),
    ("z", "f32"),
    ("origin", "vec2<f32>"),
    ("scale", "vec2<f32>"),
];
const FRACTAL2_GRID: &[PushMember] = &[
    ("count", "u32"),
    ("width", "u32"),
    ("height", "u32"),
    ("norm", "f32"),
    ("origin", "vec2<f32>"),
    ("scale", "vec2<f32>"),
];
const TILED: &[PushMember] = &[
    ("count", "u32"),
    ("first", "u32"),
    ("width", "u32"),
    ("height", "u32"),
    ("scale", "vec4<f32>"),
    ("period", "vec4<i32>"),
    ("norm", "f32"),
];
const FIGURE: &[PushMember] = &[("count", "u32"), ("size", "u32"), ("inv_size", "f32"), ("basis", "u32")];

/// The specialization constants of the 3-D fractal grid kernel: id, name, type. Frequency
/// (5) and the normalising factor (6) default to 1.0 (no change).
pub const FRACTAL_SPEC: &[(u32, &str, &str)] = &[
    (0, "octaves", "i32"),
    (1, "lacunarity", "f32"),
    (2, "gain", "f32"),
    (3, "offset", "f32"),
    (4, "shape", "i32"),
    (5, "frequency", "f32"),
    (6, "norm", "f32"),
];

/// The specialization constants of the 2-D fractal grid and the tiling kernels: those of
/// [`FRACTAL_SPEC`] but the norm, which is a push constant there.
pub const FRACTAL2_SPEC: &[(u32, &str, &str)] = &[
    (0, "octaves", "i32"),
    (1, "lacunarity", "f32"),
    (2, "gain", "f32"),
    (3, "offset", "f32"),
    (4, "shape", "i32"),
    (5, "frequency", "f32"),
];

impl Kind {
    /// The input layout at binding 0.
    pub const fn input(self) -> Input {
        match self {
            Kind::Point(_) | Kind::Peer => Input::Point,
            Kind::Cell(_) => Input::Cell,
            Kind::Grid(_) | Kind::Figure(_) => Input::None,
        }
    }

    /// Floats written per point at binding 1: the value, and with a gradient one partial
    /// derivative per coordinate ([`PointFn::outputs`]).
    pub const fn outputs(self) -> u32 {
        match self {
            Kind::Point(f) => f.outputs() as u32,
            Kind::Cell(CellFn::NoiseGrad) => 4,
            _ => 1,
        }
    }

    /// The push-constant members the kind needs (others may exist, e.g. padding).
    pub const fn push_members(self) -> &'static [PushMember] {
        match self {
            Kind::Point(PointFn::NoisePeriodic) => PERIODIC,
            Kind::Point(_) | Kind::Cell(_) | Kind::Peer => COUNT,
            Kind::Grid(GridFn::Fractal2) => FRACTAL2_GRID,
            Kind::Grid(GridFn::Tiled2 | GridFn::Tiled3) => TILED,
            Kind::Grid(_) => GRID,
            Kind::Figure(_) => FIGURE,
        }
    }

    /// The specialization constants the kind needs: id, name, type.
    pub const fn spec_constants(self) -> &'static [(u32, &'static str, &'static str)] {
        match self {
            Kind::Grid(GridFn::Fractal) => FRACTAL_SPEC,
            Kind::Grid(GridFn::Fractal2 | GridFn::Tiled2 | GridFn::Tiled3) => FRACTAL2_SPEC,
            _ => &[],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{CellFn, Kind, PointFn, Workgroup};

    #[test]
    fn outputs_are_the_value_and_one_derivative_per_coordinate() {
        let outputs = PointFn::ALL.map(|f| Kind::Point(f).outputs());
        // noise, noise_expanded, noise_grad, periodic, classic, classic_grad, noise2, noise2_grad.
        assert_eq!(outputs, [1, 1, 4, 1, 1, 4, 1, 3]);
        let dims = PointFn::ALL.map(PointFn::dimension);
        assert_eq!(dims, [3, 3, 3, 3, 3, 3, 2, 2]);
        assert_eq!(Kind::Cell(CellFn::NoiseGrad).outputs(), 4);
        assert_eq!(Kind::Cell(CellFn::Noise).outputs(), 1);
        assert_eq!(PointFn::DIMENSIONS, 2..=3);
    }

    #[test]
    fn improved_noise_and_its_gradient_have_a_form_in_each_dimension() {
        use PointFn::*;
        assert_eq!(Noise.with_dimension(2), Some(Noise2));
        assert_eq!(Noise2.with_dimension(3), Some(Noise));
        assert_eq!(NoiseGrad.with_dimension(2), Some(Noise2Grad));
        assert_eq!(Noise2Grad.with_dimension(3), Some(NoiseGrad));
        assert_eq!(Noise2Grad.with_dimension(2), Some(Noise2Grad));
        for f in [NoiseExpanded, NoisePeriodic, Classic, ClassicGrad] {
            assert_eq!(f.with_dimension(3), Some(f));
            assert_eq!(f.with_dimension(2), None);
        }
        for f in PointFn::ALL {
            assert_eq!(f.with_dimension(1), None);
            assert_eq!(f.with_dimension(4), None);
        }
    }

    #[cfg(feature = "reference")]
    #[test]
    #[allow(clippy::approx_constant, reason = "3.14 is Perlin's published test input, not pi")]
    fn the_reference_is_perlins_published_value() {
        use inoise::Noise;
        // Perlin's Java reference prints 0.13691995878400012 for noise(3.14, 42, 7); the f32
        // point nearest 3.14 is not 3.14, so the f64 reference is compared within 1e-6.
        let r = PointFn::Noise.reference64(&Noise::PERLIN, [3.14, 42.0, 7.0, 0.0]);
        assert!((r[0] - 0.136_919_958_784_000_12).abs() < 1e-6, "{r:?}");
        assert_eq!(r[1..], [0.0; 3]);
        let f = PointFn::Noise.f32_profile::<f32>(&Noise::PERLIN, [3.14, 42.0, 7.0, 0.0]);
        assert!((f64::from(f[0]) - r[0]).abs() < 1e-5, "{f:?} {r:?}");
        // At a lattice point noise and its gradient's partials are 0; the 2-D gradient has
        // three outputs and a fourth component of 0.
        assert_eq!(PointFn::NoiseGrad.reference64(&Noise::PERLIN, [1.0, 2.0, 3.0, 0.0])[0], 0.0);
        assert_eq!(PointFn::Noise2Grad.f32_profile::<f32>(&Noise::PERLIN, [0.5, 0.25, 9.0, 0.0])[3], 0.0);
        // The 2-D functions ignore the third coordinate.
        let a = PointFn::Noise2.reference64(&Noise::PERLIN, [0.3, 0.7, 0.0, 0.0]);
        let b = PointFn::Noise2.reference64(&Noise::PERLIN, [0.3, 0.7, 5.0, 0.0]);
        assert_eq!(a, b);
        // The cell form is the same function at cell + frac.
        // eval in f64 is the reference at f64 coordinates: 3.14 itself gives Perlin's digits.
        let e = PointFn::Noise.eval(&Noise::PERLIN, [3.14f64, 42.0, 7.0, 0.0]);
        assert_eq!(e[0], 0.136_919_958_784_000_12, "{e:?}");
        let cell = CellFn::Noise.reference64(&Noise::PERLIN, [3, 42, 7], [0.5, 0.25, 0.125]);
        let point = PointFn::Noise.reference64(&Noise::PERLIN, [3.5, 42.25, 7.125, 0.0]);
        assert_eq!(cell[0], point[0]);
    }

    const SHARED: Workgroup = Workgroup { size_id: 100, preferred: 512 };

    #[test]
    fn the_preferred_size_is_clamped_to_the_device() {
        // lavapipe (1024 invocations), SwiftShader (256), a device at Vulkan's minimum (128).
        assert_eq!(SHARED.size_for(128, 1024, 1024), 512);
        assert_eq!(SHARED.size_for(128, 256, 256), 256);
        assert_eq!(SHARED.size_for(128, 128, 128), 128);
        // The smaller of the two limits wins, rounded down to a power of two.
        assert_eq!(SHARED.size_for(128, 1024, 384), 256);
        assert_eq!(SHARED.size_for(128, 300, 1024), 256);
        assert_eq!(SHARED.size_for(64, 192, 1024), 128);
        // Never below the default: a device that cannot run it refuses the module.
        assert_eq!(SHARED.size_for(128, 64, 64), 128);
        // Never above the preferred size.
        assert_eq!(Workgroup { size_id: 0, preferred: 200 }.size_for(64, 1024, 1024), 128);
    }
}
