//! The comparison of a device's values with the reference: bit for bit against the f32
//! mirror (zero sign aside), or against the flush-to-zero mirror, or within a stated
//! tolerance; the f64 reference is kept for the record. A mismatch is kept the way
//! conformance suites (Amber, VkRunner, the CTS) report it: the index, the input, both
//! values in decimal and hex bits and the ULP distance.

use serde::{Deserialize, Serialize};
use std::fmt;

/// An f32 kept as its bits in JSON (a NaN or an infinity is no JSON number), for the rows a
/// checking child process sends to `inoise check`.
pub(crate) mod f32_bits {
    use serde::{Deserialize, Deserializer, Serializer};
    pub fn serialize<S: Serializer>(v: &f32, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_u32(v.to_bits())
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f32, D::Error> {
        u32::deserialize(d).map(f32::from_bits)
    }
}

/// An f64 kept as its bits in JSON, as [`f32_bits`].
pub(crate) mod f64_bits {
    use serde::{Deserialize, Deserializer, Serializer};
    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_u64(v.to_bits())
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        u64::deserialize(d).map(f64::from_bits)
    }
}

/// Distance in units in the last place between two f32 values: the number of
/// representable floats between them. `+0` and `-0` are 0 apart; NaN against NaN is
/// 0, NaN against a number is `u64::MAX`.
pub fn ulp_distance(a: f32, b: f32) -> u64 {
    if a.is_nan() || b.is_nan() {
        return if a.is_nan() && b.is_nan() { 0 } else { u64::MAX };
    }
    // Map the sign-magnitude bit patterns onto a line where adjacent floats differ by 1.
    let key = |x: f32| -> i64 {
        let b = x.to_bits() as i64;
        if b & 0x8000_0000 != 0 { -(b & 0x7fff_ffff) } else { b }
    };
    (key(a) - key(b)).unsigned_abs()
}

/// Two f32 results are the same when their bits are, or when both are zeros (the sign
/// of a zero result is unspecified, `docs/SPEC.md` §9).
pub fn same(a: f32, b: f32) -> bool {
    a.to_bits() == b.to_bits() || (a == 0.0 && b == 0.0)
}

/// One value that differed.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Mismatch {
    /// Index of the point in the module's point list.
    pub index: u64,
    /// The input, as text.
    pub input: String,
    /// Which output component (0 = value, 1..=3 = gradient).
    pub component: usize,
    /// What the device computed.
    #[serde(with = "f32_bits")]
    pub got: f32,
    /// What the Rust f32 mirror computes.
    #[serde(with = "f32_bits")]
    pub want: f32,
}

impl fmt::Display for Mismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let what = ["value", "d/dx", "d/dy", "d/dz"].get(self.component).copied().unwrap_or("out");
        write!(
            f,
            "#{} {what} at {}: got {:e} (0x{:08x}), want {:e} (0x{:08x}), {} ULP",
            self.index,
            self.input,
            self.got,
            self.got.to_bits(),
            self.want,
            self.want.to_bits(),
            ulp_distance(self.got, self.want)
        )
    }
}

/// The comparison of one module's outputs with the reference.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Tally {
    /// Values compared.
    pub values: u64,
    /// Values bit-identical to the f32 mirror.
    pub exact: u64,
    /// Largest ULP distance to the f32 mirror.
    pub max_ulp: u64,
    /// Largest |device - f64 reference|.
    #[serde(with = "f64_bits")]
    pub max_err_f64: f64,
    /// Values that differ from the preserving mirror but equal the flush-to-zero mirror
    /// (a device may flush f32 subnormals: docs/SPEC.md).
    pub flushed: u64,
    /// Points with at least one such value.
    pub flushed_points: u64,
    /// Values that differ from both mirrors but lie within the stated tolerance (only with
    /// `--tolerance contracted`).
    pub within: u64,
    /// The first mismatches (at most [`Tally::KEEP`]).
    pub mismatches: Vec<Mismatch>,
}

impl Tally {
    /// How many mismatches are kept for the report.
    pub const KEEP: usize = 10;

    /// Adds one value: the device's, the f32 mirror's and the f64 reference's.
    pub fn add(
        &mut self,
        index: u64,
        component: usize,
        input: impl FnOnce() -> String,
        got: f32,
        want: f32,
        reference: f64,
    ) {
        self.compare(index, component, input, got, &Expected { want, flushed: None, within: 0.0, reference });
    }

    /// Compares one value with what is expected of it.
    pub fn compare(
        &mut self,
        index: u64,
        component: usize,
        input: impl FnOnce() -> String,
        got: f32,
        e: &Expected,
    ) -> Match {
        self.values += 1;
        let err = (got as f64 - e.reference).abs();
        if err > self.max_err_f64 || err.is_nan() {
            self.max_err_f64 = if err.is_nan() { f64::INFINITY } else { err };
        }
        if same(got, e.want) {
            self.exact += 1;
            return Match::Exact;
        }
        if e.flushed.is_some_and(|f| same(got, f)) {
            self.flushed += 1;
            return Match::Flushed;
        }
        if (got - e.want).abs() <= e.within {
            self.within += 1;
            return Match::Within;
        }
        self.max_ulp = self.max_ulp.max(ulp_distance(got, e.want));
        if self.mismatches.len() < Self::KEEP {
            self.mismatches.push(Mismatch { index, input: input(), component, got, want: e.want });
        }
        Match::Mismatch
    }

    /// Every value bit-identical to one of the accepted mirrors, or within the tolerance.
    pub fn passed(&self) -> bool {
        self.mismatched() == 0
    }

    /// Values that matched nothing accepted.
    pub fn mismatched(&self) -> u64 {
        self.values - self.exact - self.flushed - self.within
    }
}

/// What one output value is compared with.
#[derive(Clone, Copy, Debug)]
pub struct Expected {
    /// The f32 profile's value (the preserving mirror).
    pub want: f32,
    /// The flush-to-zero mirror's value, where a device may flush.
    pub flushed: Option<f32>,
    /// The largest |got - want| accepted besides the mirrors (0: bit for bit).
    pub within: f32,
    /// The f64 reference, for the record.
    pub reference: f64,
}

/// How a value compared.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Match {
    /// Bit-identical to the preserving mirror.
    Exact,
    /// Bit-identical to the flushing mirror only.
    Flushed,
    /// Within the tolerance.
    Within,
    /// None of these.
    Mismatch,
}
