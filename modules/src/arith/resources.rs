//! Device library and resource estimator: how many DSP slices, LUTs and flip-flops each
//! arithmetic unit of the intersect test takes, for a [`Format`], a DSP slice kind
//! ([`DspKind`]) and a way of building the unit ([`Build`]), and whether a sum of units fits
//! a device ([`Part`], [`PARTS`]).
//!
//! These are estimates from stated rules, not synthesis results: good for comparing formats,
//! builds and devices, and for telling whether a design is near a device's limits.
//!
//! # What is estimated
//! - [`multiplier`]: one `W x W` product (fixed: the full `2W`-bit product; floats: the
//!   Floating-Point core's multiplier).
//! - [`dot_product`]: three multipliers and an adder tree at product width (`a·b`).
//! - [`scale3`]: three multipliers and three adders (`O + t·D`, the hit point).
//! - [`divider`], [`sqrt`]: the radix-2 digit recurrences of [`crate::units`].
//! - [`adder`], [`comparator`], [`register`]: fixed-point fabric, `bits` wide;
//!   [`add_unit`]: the adder of a format.
//!
//! # Rules (fixed point, `W` = the format's width)
//! - **DSP tiling** ([`dsp_slices`]): a signed `a x b` product on a slice with signed ports
//!   `(P, Q)` (25 x 18 for DSP48E and DSP48E1, 27 x 18 for DSP48E2) takes one signed piece per
//!   port plus unsigned pieces of `P − 1` and `Q − 1` bits: `pieces(a, P) · pieces(b, Q)`
//!   slices, `pieces(n, p) = 1 + ceil(max(0, n − p) / (p − 1))`, the wider operand on the
//!   wider port. For DSP48E and DSP48E1 this is [`crate::units::dsp48e_slices`].
//! - **Partial products**: the pieces along the 18-bit port of one piece of the other form a
//!   cascade column (PCIN/PCOUT with its 17-bit shift, UG193), summed inside the slices; the
//!   columns (one per piece along the wide port) are summed by `columns − 1` fabric adders of
//!   `2W` bits.
//! - **Adders** ([`adder`]): a `b`-bit adder or subtracter is `b` LUT6 on the carry chain
//!   (one LUT per bit, UG190 / UG474 / UG574), no flip-flop. **Comparator** ([`comparator`]):
//!   `ceil(b / 2)` LUTs (two bit pairs per dual-output LUT6 on the carry chain, *assumed*).
//!   **Register** ([`register`]): `b` flip-flops. **3:1 multiplexer**: one LUT6 per bit.
//! - **Post-adder absorption**: the 48-bit post-adder and P cascade absorb a sum of products
//!   (and the `+ O` of [`scale3`] through the C port) when each product is a single column
//!   (`pieces(W, P) = 1`) and the `2W`-bit product fits the 48-bit P (`W <= 24`);
//!   otherwise the sums are fabric adders: the dot product's two adders are `2W + 2` bits
//!   (two carry bits for three terms), [`scale3`]'s three are `2W`.
//! - **Registers** ([`Build`]): `Combinational` has none (the DSP's A/B, M and P registers
//!   bypassed, as the seed's combinational products); `Registered` and `Pipelined` use the
//!   slice's own A/B, M, P registers (no fabric flip-flops), register every fabric adder
//!   (its width in flip-flops) and delay the inputs of a cascade column's later slices
//!   beyond what the two-deep A/B registers hold: slice `k` (from 0) of a column needs
//!   `max(0, k − 1)` stages of its `P + Q` input bits. `Iterative` (dot product, scale)
//!   reuses one registered multiplier and one adder over the three terms, with two 3:1
//!   operand multiplexers, a `2W + 2`-bit (dot) or `2W`-bit (scale) result register and a
//!   2-bit counter (2 LUTs, 2 flip-flops).
//! - **Divider** (radix-2 non-restoring, as LogiCORE Divider Generator DS530 / PG151's
//!   radix-2 option): `steps = W` stages, each one `(W + 1)`-bit adder/subtracter; pipelined,
//!   each stage registers its partial remainder (`W + 1`), the divisor (`W`) and the
//!   quotient bits with the dividend bits still to come (`W`): `3W + 1` flip-flops; sign
//!   handling (conditional negation of the `2W`-bit dividend, the divisor and the quotient)
//!   `4W` LUTs; input and output registers `3W + W` flip-flops (not in `Combinational`,
//!   an unregistered array of the `steps` stages). Iterative: one stage, a load multiplexer
//!   (`W + 1` LUTs), one stage's registers, a step counter of `ceil(log2(steps + 1))` bits
//!   (as many LUTs and flip-flops), a busy flip-flop and the input and output registers.
//! - **Square root** (digit by digit, as [`crate::units::digit_sqrt`]; LogiCORE CORDIC DS249 /
//!   PG105 square root): `steps = W` stages of a `(W + 2)`-bit adder/subtracter; pipelined
//!   stage registers `(W + 2) + 2W` (remainder, root so far with the radicand bits still to
//!   come); no sign handling; input and output registers `2W + W`; iterative as the divider.
//!
//! The divider and square root rules could not be set against the resource tables of DS530,
//! PG151, DS249 or PG105: those tables were not found in any copy we could read, so these two
//! rules are *assumed* and only their structure follows the data sheets.
//!
//! # Floating point (`f32`, `f64`)
//! Multiply and add/subtract are the LogiCORE Floating-Point Operator's own figures:
//! Vitis HLS 2024.2 synthesis estimates of Floating-Point v7.1 (PG060) instances on an
//! XC7Z020 (7-series fabric, DSP48E1) at a 10 ns clock, read from the Instance tables of
//! published `csynth` reports (the latency is what HLS chose at 100 MHz, not the core's
//! maximum):
//!
//! | operator | build | latency | DSP | FF | LUT |
//! |---|---|---:|---:|---:|---:|
//! | `f32` multiply | max DSP usage | 4 | 3 | 143 | 321 |
//! | `f32` add/subtract | full DSP usage | 5 | 2 | 205 | 390 |
//! | `f64` multiply | max DSP usage | 7 | 11 | 342 | 586 |
//! | `f64` add/subtract | full DSP usage | 7 | 3 | 630 | 1141 |
//!
//! The same figures are used on DSP48E (Virtex-5; DS335 v5.0's tables were not found) and
//! DSP48E2 (UltraScale+) slices: *assumed*. The tiling rule gives 2 slices for the `f32`
//! significand product (25 x 25 with the sign, as [`crate::units::Multiplier`]) and 12 for
//! `f64` (54 x 54); the core takes 3 and 11.
//!
//! Divide and square root (no DSP) are *assumed*, from the recurrence rule over the
//! significand (`steps` = 24 or 53 as in [`crate::units`], stages of `s + 2` bits for an
//! `s`-bit significand, stage registers `(s + 2) + 2s` plus the exponent and sign carried
//! along, `e + 2` bits) with an overhead of an `(e + 2)`-bit exponent adder, an `s`-bit
//! normalising multiplexer, an `s`-bit rounding incrementer and 32 LUTs of special-case
//! logic, and input and output registers of the operand and result words. A dot product is
//! 3 multipliers and 2 adders, [`scale3`] 3 multipliers and 3 adders; iterative, one of each
//! with two 3:1 operand multiplexers and a 2-bit counter. Floating-point units are always
//! pipelined cores: `Combinational` and `Registered` give the same figures.
//!
//! # Sources
//!
//! | document | what it gives |
//! |---|---|
//! | UG193 Virtex-5 FPGA XtremeDSP Design Considerations (v3.5) | DSP48E: 25 x 18, 48-bit P, PCIN with 17-bit shift, A/B, M, P registers |
//! | UG479 7 Series DSP48E1 Slice User Guide | DSP48E1: 25 x 18, 48-bit P |
//! | UG579 UltraScale Architecture DSP Slice User Guide (v1.9) | DSP48E2: 27 x 18, 48-bit P |
//! | UG190 Virtex-5 FPGA User Guide (v5.0); UG474; UG574 (v1.5) | LUT6 and carry chain, one LUT per adder bit; 8 LUTs and 16 FFs per UltraScale CLB |
//! | DS100 Virtex-5 Family Overview | XC5VLX110T, XC5VSX95T |
//! | DS180 7 Series FPGAs Data Sheet: Overview | XC7A200T |
//! | DS890 UltraScale Architecture and Product Overview | XCKU5P |
//! | DS891 Zynq UltraScale+ MPSoC Data Sheet: Overview | XCZU9EG |
//! | PG060 Floating-Point Operator v7.1 (via Vitis HLS 2024.2 estimates) | floating-point multiply, add |
//! | DS335 Floating-Point Operator v5.0 (March 2011) | structure only (tables not found) |
//! | DS530 Divider Generator v3.0; PG151 Divider Generator v5.1 | radix-2 structure only (tables not found) |
//! | DS249 CORDIC v4.0; PG105 CORDIC v6.0 | square-root structure only (tables not found) |
//!
//! # Parts
//!
//! | part | family | DSP | LUTs | FFs | block RAM (Kb) | figures |
//! |---|---|---:|---:|---:|---:|---|
//! | XC5VLX110T (XUPV5, the seed's board) | Virtex-5 LXT | 64 DSP48E | 69,120 | 69,120 | 5,328 | DS100 (17,280 slices of 4 LUT6 and 4 flip-flops), not re-read; block RAM (148 x 36 Kb) recalled, *assumed* |
//! | XC5VSX95T | Virtex-5 SXT | 640 DSP48E | 58,880 | 58,880 | 8,784 | DS100; matched by an ISE map report (14,720 slices, 244 block RAMs) |
//! | XC7A200T | Artix-7 | 740 DSP48E1 | 134,600 | 269,200 | 13,140 | DS180; matched by Vivado `report_utilization` (365 block RAM tiles) |
//! | XCKU5P | Kintex UltraScale+ | 1,824 DSP48E2 | 216,960 | 433,920 | 17,280 | DS890; LUTs (27,120 CLBs) from Vivado's part data; FFs = 2 x LUTs (UG574); DSP and block RAM (480 x 36 Kb) recalled, *assumed* |
//! | XCZU9EG | Zynq UltraScale+ | 2,520 DSP48E2 | 274,080 | 548,160 | 32,832 | DS891; matched by Vivado `report_utilization` (912 block RAM tiles) |
//!
//! The seed's report ("Ray Tracing Hardware Accelerator", MIT 6.375, 2010) does not name its
//! device; its "64 multipliers" match the XC5VLX110T's 64 DSP48E slices (*assumed*).
//!
//! # Examples
//! ```
//! use modules::arith::resources::{
//!     divider, dot_product, dsp_slices, multiplier, part, Build, DspKind, Resources,
//! };
//! use modules::format::Format;
//! let q = "q16.16".parse::<Format>().unwrap();
//! // A q16.16 product on DSP48E: 2 x 2 pieces.
//! assert_eq!(dsp_slices(DspKind::Dsp48e, 32, 32), 4);
//! assert_eq!(multiplier(q, DspKind::Dsp48e, Build::Registered).dsp, 4);
//! // The pipelined q16.16 dot product: 12 slices; per product one 64-bit column adder, and
//! // two 66-bit adders for the sum, all registered.
//! let dot = dot_product(q, DspKind::Dsp48e, Build::Pipelined);
//! assert_eq!(dot, Resources { dsp: 12, luts: 3 * 64 + 2 * 66, flip_flops: 3 * 64 + 2 * 66 });
//! // Five fit the seed's board, six do not (64 DSP48E).
//! let lx110t = part("xc5vlx110t").unwrap();
//! assert!(std::iter::repeat_n(dot, 5).sum::<Resources>().fits(lx110t));
//! assert!(!std::iter::repeat_n(dot, 6).sum::<Resources>().fits(lx110t));
//! // Dividers: q16.16 has 32 quotient steps of 33 bits, f32 24 of 26 bits plus its
//! // exponent, normalisation, rounding and special cases.
//! assert_eq!(divider(q, Build::Pipelined).luts, 32 * 33 + 4 * 32);
//! assert_eq!(divider(Format::F32, Build::Pipelined).luts, 24 * 26 + 10 + 24 + 24 + 32);
//! ```

use std::iter::Sum;
use std::ops::{Add, AddAssign};

use crate::arith::format::Format;
use crate::arith::units::Implementation;

/// A DSP slice kind: its signed multiplier ports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum DspKind {
    /// Virtex-5 DSP48E: 25 x 18 signed multiplier, 48-bit post-adder (UG193).
    Dsp48e,
    /// 7-series DSP48E1: 25 x 18 signed multiplier, 48-bit post-adder (UG479).
    Dsp48e1,
    /// UltraScale / UltraScale+ DSP48E2: 27 x 18 signed multiplier, 48-bit post-adder (UG579).
    Dsp48e2,
}

impl DspKind {
    /// Every kind.
    pub const ALL: [DspKind; 3] = [DspKind::Dsp48e, DspKind::Dsp48e1, DspKind::Dsp48e2];

    /// Signed multiplier port widths `(wide, narrow)` (UG193, UG479, UG579).
    pub fn ports(self) -> (u32, u32) {
        match self {
            DspKind::Dsp48e | DspKind::Dsp48e1 => (25, 18),
            DspKind::Dsp48e2 => (27, 18),
        }
    }

    /// `"DSP48E"`, `"DSP48E1"` or `"DSP48E2"`.
    pub fn name(self) -> &'static str {
        match self {
            DspKind::Dsp48e => "DSP48E",
            DspKind::Dsp48e1 => "DSP48E1",
            DspKind::Dsp48e2 => "DSP48E2",
        }
    }
}

impl std::fmt::Display for DspKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Width of the post-adder / P cascade of every kind (UG193, UG479, UG579).
pub const POST_ADDER_BITS: u32 = 48;

/// Pieces of an `n`-bit signed operand on a `port`-bit signed port: one signed piece, then
/// unsigned pieces of `port − 1` bits.
fn pieces(n: u32, port: u32) -> u32 {
    1 + n.saturating_sub(port).div_ceil(port - 1)
}

/// `(pieces on the wide port, pieces on the narrow port)` of a signed `a x b` product, the
/// wider operand on the wider port.
fn tiling(kind: DspKind, a_bits: u32, b_bits: u32) -> (u32, u32) {
    let (wide, narrow) = kind.ports();
    let (a, b) = if a_bits >= b_bits {
        (a_bits, b_bits)
    } else {
        (b_bits, a_bits)
    };
    (pieces(a, wide), pieces(b, narrow))
}

/// DSP slices for a signed `a_bits x b_bits` product (see the module docs).
///
/// ```
/// use modules::arith::resources::{dsp_slices, DspKind};
/// assert_eq!(dsp_slices(DspKind::Dsp48e, 25, 18), 1);
/// assert_eq!(dsp_slices(DspKind::Dsp48e1, 32, 32), 4);
/// assert_eq!(dsp_slices(DspKind::Dsp48e2, 27, 18), 1);
/// assert_eq!(dsp_slices(DspKind::Dsp48e2, 64, 64), 12);
/// ```
pub fn dsp_slices(kind: DspKind, a_bits: u32, b_bits: u32) -> u32 {
    let (a, b) = tiling(kind, a_bits, b_bits);
    a * b
}

/// An FPGA part: its family, DSP slices and fabric.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Part {
    /// Part name, e.g. `"XC5VLX110T"`.
    pub name: &'static str,
    /// Device family.
    pub family: &'static str,
    /// Its DSP slice kind.
    pub dsp_kind: DspKind,
    /// DSP slices.
    pub dsp_slices: u32,
    /// 6-input LUTs.
    pub luts: u32,
    /// Slice flip-flops.
    pub flip_flops: u32,
    /// Block RAM in Kb.
    pub block_ram_kbits: u32,
    /// Where the figures come from.
    pub source: &'static str,
}

impl serde::Serialize for DspKind {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

/// The device library (see the module docs' parts table).
pub const PARTS: &[Part] = &[
    Part {
        name: "XC5VLX110T",
        family: "Virtex-5 LXT",
        dsp_kind: DspKind::Dsp48e,
        // DS100 Virtex-5 Family Overview (not re-read): 64 DSP48E slices.
        dsp_slices: 64,
        // DS100 (not re-read): 17,280 slices of 4 LUT6 and 4 flip-flops each.
        luts: 69_120,
        flip_flops: 69_120,
        // 148 blocks of 36 Kb, recalled from DS100, not re-read: *assumed*.
        block_ram_kbits: 5_328,
        source: "DS100 Virtex-5 Family Overview, not re-read (block RAM recalled, assumed); the XUPV5 board's device",
    },
    Part {
        name: "XC5VSX95T",
        family: "Virtex-5 SXT",
        dsp_kind: DspKind::Dsp48e,
        // DS100; an ISE map report on this part gives "out of 640" DSP48Es.
        dsp_slices: 640,
        // DS100; the ISE map report: 14,720 slices, 58,880 slice registers.
        luts: 58_880,
        flip_flops: 58_880,
        // The ISE map report: 244 block RAMs, 8,784 Kb.
        block_ram_kbits: 8_784,
        source: "DS100 Virtex-5 Family Overview; matched by an ISE map report (14,720 slices, 244 block RAMs)",
    },
    Part {
        name: "XC7A200T",
        family: "Artix-7",
        dsp_kind: DspKind::Dsp48e1,
        // DS180; Vivado report_utilization on this part: 740 DSPs available.
        dsp_slices: 740,
        // Vivado report_utilization: 134,600 slice LUTs, 269,200 slice registers.
        luts: 134_600,
        flip_flops: 269_200,
        // Vivado report_utilization: 365 block RAM tiles of 36 Kb.
        block_ram_kbits: 13_140,
        source: "DS180 7 Series FPGAs Data Sheet: Overview; matched by Vivado report_utilization",
    },
    Part {
        name: "XCKU5P",
        family: "Kintex UltraScale+",
        dsp_kind: DspKind::Dsp48e2,
        // Recalled from DS890, not re-read: *assumed*.
        dsp_slices: 1_824,
        // Vivado's part data for xcku5p: 216,960 CLB LUTs in 27,120 CLBs.
        luts: 216_960,
        // 16 flip-flops per 8-LUT CLB (UG574): twice the LUTs.
        flip_flops: 433_920,
        // 480 blocks of 36 Kb, recalled from DS890: *assumed*.
        block_ram_kbits: 17_280,
        source: "DS890 UltraScale Architecture and Product Overview (DSP and block RAM recalled, assumed); LUTs from Vivado's part data; FFs = 2 x LUTs (UG574)",
    },
    Part {
        name: "XCZU9EG",
        family: "Zynq UltraScale+",
        dsp_kind: DspKind::Dsp48e2,
        // DS891; Vivado report_utilization on xczu9eg: 2,520 DSPs available.
        dsp_slices: 2_520,
        // Vivado report_utilization: 274,080 CLB LUTs, 548,160 CLB registers.
        luts: 274_080,
        flip_flops: 548_160,
        // Vivado report_utilization: 912 block RAM tiles of 36 Kb.
        block_ram_kbits: 32_832,
        source: "DS891 Zynq UltraScale+ MPSoC Data Sheet: Overview; matched by Vivado report_utilization",
    },
];

/// The part named `name` (case-insensitive, surrounding spaces ignored).
///
/// ```
/// use modules::arith::resources::part;
/// assert_eq!(part(" xc5vlx110t ").unwrap().dsp_slices, 64);
/// assert!(part("xc9z999").is_none());
/// ```
pub fn part(name: &str) -> Option<&'static Part> {
    let name = name.trim();
    PARTS.iter().find(|p| p.name.eq_ignore_ascii_case(name))
}

/// The names of [`PARTS`], in order.
pub fn part_names() -> Vec<&'static str> {
    PARTS.iter().map(|p| p.name).collect()
}

/// DSP slices, LUTs and flip-flops a unit takes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct Resources {
    /// DSP slices.
    pub dsp: u32,
    /// 6-input LUTs.
    pub luts: u32,
    /// Flip-flops.
    pub flip_flops: u32,
}

impl Resources {
    /// All three within `part`'s.
    pub fn fits(&self, part: &Part) -> bool {
        self.dsp <= part.dsp_slices && self.luts <= part.luts && self.flip_flops <= part.flip_flops
    }

    /// `n` copies (saturating).
    pub fn times(self, n: u32) -> Resources {
        Resources {
            dsp: self.dsp.saturating_mul(n),
            luts: self.luts.saturating_mul(n),
            flip_flops: self.flip_flops.saturating_mul(n),
        }
    }
}

impl Add for Resources {
    type Output = Resources;
    /// Saturating sum.
    fn add(self, o: Resources) -> Resources {
        Resources {
            dsp: self.dsp.saturating_add(o.dsp),
            luts: self.luts.saturating_add(o.luts),
            flip_flops: self.flip_flops.saturating_add(o.flip_flops),
        }
    }
}

impl AddAssign for Resources {
    fn add_assign(&mut self, o: Resources) {
        *self = *self + o;
    }
}

impl Sum for Resources {
    fn sum<I: Iterator<Item = Resources>>(iter: I) -> Resources {
        iter.fold(Resources::default(), Add::add)
    }
}

impl<'a> Sum<&'a Resources> for Resources {
    fn sum<I: Iterator<Item = &'a Resources>>(iter: I) -> Resources {
        iter.copied().sum()
    }
}

/// How a unit is built.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Build {
    /// No pipeline registers: the seed's combinational products (DSP registers bypassed);
    /// a divider or root as an unregistered array of its stages.
    Combinational,
    /// DSP A/B, M and P registers, registered fabric adders; a divider or root as
    /// [`Build::Pipelined`].
    Registered,
    /// One stage (divider, root) or one multiplier and adder (dot product, scale) reused.
    Iterative,
    /// One stage per step with registers between; three registered multipliers.
    Pipelined,
}

impl Build {
    /// Every build.
    pub const ALL: [Build; 4] = [
        Build::Combinational,
        Build::Registered,
        Build::Iterative,
        Build::Pipelined,
    ];

    fn registered(self) -> bool {
        self != Build::Combinational
    }
}

impl From<Implementation> for Build {
    fn from(i: Implementation) -> Build {
        match i {
            Implementation::Iterative => Build::Iterative,
            Implementation::Pipelined => Build::Pipelined,
        }
    }
}

/// `luts` LUTs alone.
fn lut_only(luts: u32) -> Resources {
    Resources {
        luts,
        ..Resources::default()
    }
}

/// `flip_flops` flip-flops alone.
fn ff_only(flip_flops: u32) -> Resources {
    Resources {
        flip_flops,
        ..Resources::default()
    }
}

/// A `bits`-bit fixed-point adder or subtracter: `bits` LUT6 on the carry chain.
pub fn adder(bits: u32) -> Resources {
    lut_only(bits)
}

/// A `bits`-bit magnitude comparator: `ceil(bits / 2)` LUTs (*assumed*, module docs).
pub fn comparator(bits: u32) -> Resources {
    lut_only(bits.div_ceil(2))
}

/// A `bits`-bit register: `bits` flip-flops.
pub fn register(bits: u32) -> Resources {
    ff_only(bits)
}

/// A `bits`-bit 3:1 multiplexer: one LUT6 per bit.
fn mux3(bits: u32) -> Resources {
    lut_only(bits)
}

/// The 2-bit term counter of the iterative dot product and scale.
fn term_counter() -> Resources {
    adder(2) + register(2)
}

/// Whether the post-adder and P cascade absorb sums of `a x b` products.
fn absorbed(kind: DspKind, a: u32, b: u32) -> bool {
    tiling(kind, a, b).0 == 1 && a + b <= POST_ADDER_BITS
}

/// A fabric adder of `bits`, with its output register when `build` registers.
fn fabric_adder(bits: u32, build: Build) -> Resources {
    adder(bits)
        + if build.registered() {
            register(bits)
        } else {
            Resources::default()
        }
}

/// One signed `bits x bits` product with the full `2·bits` result (module docs' rules).
pub fn fixed_multiplier(bits: u32, dsp: DspKind, build: Build) -> Resources {
    fixed_multiplier_ab(bits, bits, dsp, build)
}

/// One signed `a x b` product with the full `a + b`-bit result: [`fixed_multiplier`]'s rules
/// with each operand's own width (the wider on the wider port).
pub fn fixed_multiplier_ab(a: u32, b: u32, dsp: DspKind, build: Build) -> Resources {
    let (columns, rows) = tiling(dsp, a, b);
    let (wide, narrow) = dsp.ports();
    let column_sums = (0..columns.saturating_sub(1))
        .map(|_| fabric_adder(a + b, build))
        .sum::<Resources>();
    let alignment = if build.registered() {
        // Slice k of a column waits k cycles; the two-deep A/B registers hold one of them.
        let stages: u32 = (0..rows).map(|k| k.saturating_sub(1)).sum();
        register(columns * stages * (wide + narrow))
    } else {
        Resources::default()
    };
    Resources {
        dsp: columns * rows,
        ..Resources::default()
    } + column_sums
        + alignment
}

/// The three-term dot product of `bits`-bit operands (module docs' rules).
pub fn fixed_dot_product(bits: u32, dsp: DspKind, build: Build) -> Resources {
    fixed_dot_product_ab(bits, bits, dsp, build)
}

/// The three-term dot product of `a`-bit by `b`-bit operands ([`fixed_dot_product`]'s rules,
/// sums `a + b + 2` bits).
pub fn fixed_dot_product_ab(a: u32, b: u32, dsp: DspKind, build: Build) -> Resources {
    let sum_bits = a + b + 2;
    match build {
        Build::Iterative => {
            let sum = if absorbed(dsp, a, b) {
                Resources::default()
            } else {
                adder(sum_bits)
            };
            fixed_multiplier_ab(a, b, dsp, Build::Registered)
                + sum
                + register(sum_bits)
                + mux3(a)
                + mux3(b)
                + term_counter()
        }
        _ => {
            let tree = if absorbed(dsp, a, b) {
                Resources::default()
            } else {
                fabric_adder(sum_bits, build).times(2)
            };
            fixed_multiplier_ab(a, b, dsp, build).times(3) + tree
        }
    }
}

/// `O + t·D` for `bits`-bit operands: three products and three additions at product width.
pub fn fixed_scale3(bits: u32, dsp: DspKind, build: Build) -> Resources {
    fixed_scale3_ab(bits, bits, dsp, build)
}

/// `O + t·D` for `a`-bit by `b`-bit products ([`fixed_scale3`]'s rules, sums `a + b` bits).
pub fn fixed_scale3_ab(a: u32, b: u32, dsp: DspKind, build: Build) -> Resources {
    let product_bits = a + b;
    match build {
        Build::Iterative => {
            let sum = if absorbed(dsp, a, b) {
                Resources::default()
            } else {
                adder(product_bits)
            };
            fixed_multiplier_ab(a, b, dsp, Build::Registered)
                + sum
                + register(product_bits)
                + mux3(a)
                + mux3(b)
                + term_counter()
        }
        _ => {
            let sums = if absorbed(dsp, a, b) {
                Resources::default()
            } else {
                fabric_adder(product_bits, build).times(3)
            };
            fixed_multiplier_ab(a, b, dsp, build).times(3) + sums
        }
    }
}

/// Three 2x2 determinants `a·b − c·d` for `a`-bit by `b`-bit products (a cross product, a
/// triangle's edge functions): [`fixed_scale3_ab`]'s three products and three subtractions,
/// and three more products.
pub fn fixed_cross3_ab(a: u32, b: u32, dsp: DspKind, build: Build) -> Resources {
    fixed_scale3_ab(a, b, dsp, build) + fixed_multiplier_ab(a, b, dsp, build).times(3)
}

/// A radix-2 digit recurrence: `steps` stages of a `stage_bits` adder/subtracter.
#[derive(Clone, Copy, Debug)]
struct Recurrence {
    steps: u32,
    stage_bits: u32,
    /// Flip-flops between two pipelined stages (one stage's state when iterative).
    stage_state_bits: u32,
    /// Input plus output register bits.
    io_bits: u32,
    /// LUTs outside the stages (sign handling, floating-point overhead).
    extra_luts: u32,
}

impl Recurrence {
    fn resources(self, build: Build) -> Resources {
        let extra = lut_only(self.extra_luts);
        match build {
            Build::Combinational => adder(self.stage_bits).times(self.steps) + extra,
            Build::Registered | Build::Pipelined => {
                adder(self.stage_bits).times(self.steps)
                    + register(self.stage_state_bits).times(self.steps)
                    + register(self.io_bits)
                    + extra
            }
            Build::Iterative => {
                let counter_bits = 32 - self.steps.leading_zeros();
                adder(self.stage_bits)
                    + lut_only(self.stage_bits) // load multiplexer
                    + register(self.stage_state_bits)
                    + adder(counter_bits)
                    + register(counter_bits)
                    + register(1) // busy
                    + register(self.io_bits)
                    + extra
            }
        }
    }
}

/// The signed `2W / W` divider of a `bits`-wide fixed format (module docs' rules).
pub fn fixed_divider(bits: u32, build: Build) -> Resources {
    fixed_divider_ab(bits, bits, build)
}

/// The signed divider of a `q_bits + d_bits`-bit dividend by a `d_bits`-bit divisor with a
/// `q_bits` quotient ([`fixed_divider`]'s rules: `q_bits` stages of a `d_bits + 1` adder,
/// stage state `(d + 1) + d + q`, input and output `2q + 2d`, sign handling `2q + 2d` LUTs).
pub fn fixed_divider_ab(q_bits: u32, d_bits: u32, build: Build) -> Resources {
    Recurrence {
        steps: q_bits,
        stage_bits: d_bits + 1,
        stage_state_bits: (d_bits + 1) + d_bits + q_bits,
        io_bits: 2 * q_bits + 2 * d_bits,
        extra_luts: 2 * q_bits + 2 * d_bits,
    }
    .resources(build)
}

/// The square root of a `2W`-bit radicand, `bits`-bit root (module docs' rules).
pub fn fixed_sqrt(bits: u32, build: Build) -> Resources {
    Recurrence {
        steps: bits,
        stage_bits: bits + 2,
        stage_state_bits: 3 * bits + 2,
        io_bits: 3 * bits,
        extra_luts: 0,
    }
    .resources(build)
}

/// A floating-point format's significand bits (hidden bit included) and exponent bits.
fn float_fields(format: Format) -> Option<(u32, u32)> {
    match format {
        Format::F32 => Some((24, 8)),
        Format::F64 => Some((53, 11)),
        Format::Fixed(_) => None,
    }
}

/// Vitis HLS 2024.2 estimate of Floating-Point v7.1 `fmul`, max DSP usage, XC7Z020, 10 ns.
const F32_MULTIPLY: Resources = Resources {
    dsp: 3,
    luts: 321,
    flip_flops: 143,
};
/// Vitis HLS 2024.2 estimate of Floating-Point v7.1 `fadd`, full DSP usage, XC7Z020, 10 ns.
const F32_ADD: Resources = Resources {
    dsp: 2,
    luts: 390,
    flip_flops: 205,
};
/// Vitis HLS 2024.2 estimate of Floating-Point v7.1 `dmul`, max DSP usage, XC7Z020, 10 ns.
const F64_MULTIPLY: Resources = Resources {
    dsp: 11,
    luts: 586,
    flip_flops: 342,
};
/// Vitis HLS 2024.2 estimate of Floating-Point v7.1 `dadd`, full DSP usage, XC7Z020, 10 ns.
const F64_ADD: Resources = Resources {
    dsp: 3,
    luts: 1_141,
    flip_flops: 630,
};
/// Special-case (zero, infinity, NaN, denormal) logic of a floating-point divider or root
/// (*assumed*).
const FLOAT_SPECIAL_CASE_LUTS: u32 = 32;

fn float_multiply(format: Format) -> Resources {
    if format == Format::F64 {
        F64_MULTIPLY
    } else {
        F32_MULTIPLY
    }
}

fn float_add(format: Format) -> Resources {
    if format == Format::F64 {
        F64_ADD
    } else {
        F32_ADD
    }
}

/// The floating-point divider or root's overhead LUTs (exponent, normalise, round, special
/// cases; *assumed*).
fn float_overhead_luts(significand: u32, exponent: u32) -> u32 {
    (exponent + 2) + significand + significand + FLOAT_SPECIAL_CASE_LUTS
}

/// The adder of a format: a `W`-bit fabric adder for fixed, the core's adder for floats.
pub fn add_unit(format: Format) -> Resources {
    match format {
        Format::Fixed(ff) => adder(ff.total_bits()),
        f => float_add(f),
    }
}

/// One multiplier of `format` (fixed: [`fixed_multiplier`] at the format's width).
pub fn multiplier(format: Format, dsp: DspKind, build: Build) -> Resources {
    match format {
        Format::Fixed(ff) => fixed_multiplier(ff.total_bits(), dsp, build),
        f => float_multiply(f),
    }
}

/// The three-term dot product of `format` (fixed: [`fixed_dot_product`]).
pub fn dot_product(format: Format, dsp: DspKind, build: Build) -> Resources {
    match format {
        Format::Fixed(ff) => fixed_dot_product(ff.total_bits(), dsp, build),
        f => match build {
            Build::Iterative => {
                float_multiply(f) + float_add(f) + mux3(f.total_bits()).times(2) + term_counter()
            }
            _ => float_multiply(f).times(3) + float_add(f).times(2),
        },
    }
}

/// `O + t·D` of `format` (fixed: [`fixed_scale3`]).
pub fn scale3(format: Format, dsp: DspKind, build: Build) -> Resources {
    match format {
        Format::Fixed(ff) => fixed_scale3(ff.total_bits(), dsp, build),
        f => match build {
            Build::Iterative => {
                float_multiply(f) + float_add(f) + mux3(f.total_bits()).times(2) + term_counter()
            }
            _ => float_multiply(f).times(3) + float_add(f).times(3),
        },
    }
}

/// Three 2x2 determinants of `format` (fixed: [`fixed_cross3_ab`] at the format's width;
/// floats: [`scale3`] and three more multipliers).
pub fn cross3(format: Format, dsp: DspKind, build: Build) -> Resources {
    match format {
        Format::Fixed(ff) => {
            let w = ff.total_bits();
            fixed_cross3_ab(w, w, dsp, build)
        }
        f => scale3(f, dsp, build) + float_multiply(f).times(3),
    }
}

/// The divider of `format` (fixed: [`fixed_divider`]; floats: the significand recurrence,
/// *assumed*).
pub fn divider(format: Format, build: Build) -> Resources {
    match float_fields(format) {
        None => fixed_divider(format.total_bits(), build),
        Some((s, e)) => Recurrence {
            steps: s,
            stage_bits: s + 2,
            stage_state_bits: (s + 2) + 2 * s + (e + 2),
            io_bits: 3 * format.total_bits(),
            extra_luts: float_overhead_luts(s, e),
        }
        .resources(build),
    }
}

/// The square root of `format` (fixed: [`fixed_sqrt`]; floats: the significand recurrence,
/// *assumed*).
pub fn sqrt(format: Format, build: Build) -> Resources {
    match float_fields(format) {
        None => fixed_sqrt(format.total_bits(), build),
        Some((s, e)) => Recurrence {
            steps: s,
            stage_bits: s + 2,
            stage_state_bits: (s + 2) + 2 * s + (e + 2),
            io_bits: 2 * format.total_bits(),
            extra_luts: float_overhead_luts(s, e),
        }
        .resources(build),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arith::format::FixedFormat;
    use crate::arith::units;

    fn q16() -> Format {
        Format::Fixed(FixedFormat::Q16_16)
    }

    /// `a <= b` in every component.
    fn le(a: Resources, b: Resources) -> bool {
        a.dsp <= b.dsp && a.luts <= b.luts && a.flip_flops <= b.flip_flops
    }

    #[test]
    fn dsp_tiling_matches_units_on_25x18() {
        for kind in [DspKind::Dsp48e, DspKind::Dsp48e1] {
            for a in 1..=64 {
                for b in 1..=64 {
                    assert_eq!(
                        dsp_slices(kind, a, b),
                        units::dsp48e_slices(a, b),
                        "{kind} {a}x{b}"
                    );
                }
            }
        }
    }

    #[test]
    fn dsp48e2_tiling() {
        assert_eq!(DspKind::Dsp48e2.ports(), (27, 18));
        assert_eq!(DspKind::Dsp48e.ports(), (25, 18));
        assert_eq!(DspKind::Dsp48e1.name(), "DSP48E1");
        assert_eq!(dsp_slices(DspKind::Dsp48e2, 24, 17), 1);
        assert_eq!(dsp_slices(DspKind::Dsp48e2, 17, 24), 1);
        assert_eq!(dsp_slices(DspKind::Dsp48e2, 27, 18), 1);
        // 26 bits fit DSP48E2's wide port, not DSP48E's.
        assert_eq!(dsp_slices(DspKind::Dsp48e2, 26, 18), 1);
        assert_eq!(dsp_slices(DspKind::Dsp48e, 26, 18), 2);
        assert_eq!(dsp_slices(DspKind::Dsp48e2, 28, 18), 2);
        assert_eq!(dsp_slices(DspKind::Dsp48e2, 27, 19), 2);
        // Never more slices than on 25 x 18.
        for a in 1..=64 {
            for b in 1..=64 {
                assert!(dsp_slices(DspKind::Dsp48e2, a, b) <= units::dsp48e_slices(a, b));
            }
        }
    }

    #[test]
    fn parts() {
        let names = part_names();
        assert_eq!(names.len(), PARTS.len());
        assert!(names.len() >= 5);
        for (i, n) in names.iter().enumerate() {
            assert_eq!(part(n).unwrap().name, *n);
            assert_eq!(part(&n.to_ascii_lowercase()).unwrap().name, *n);
            assert!(names[i + 1..].iter().all(|m| !m.eq_ignore_ascii_case(n)));
        }
        let seed = part("Xc5vLx110T").unwrap();
        assert_eq!(
            (seed.dsp_kind, seed.dsp_slices, seed.luts, seed.flip_flops),
            (DspKind::Dsp48e, 64, 69_120, 69_120)
        );
        assert_eq!(part("xc5vsx95t").unwrap().dsp_slices, 640);
        assert_eq!(part("XCKU5P").unwrap().dsp_kind, DspKind::Dsp48e2);
        assert!(part("").is_none());
        assert!(part("xc5vlx110").is_none());
        for p in PARTS {
            assert!(!p.source.is_empty() && !p.family.is_empty());
            assert!(p.dsp_slices > 0 && p.luts > 0 && p.flip_flops >= p.luts);
        }
        let json = serde_json::to_string(seed).unwrap();
        assert!(json.contains("\"dsp_kind\":\"DSP48E\""), "{json}");
    }

    #[test]
    fn sums_and_fits() {
        let a = Resources {
            dsp: 1,
            luts: 10,
            flip_flops: 100,
        };
        let b = Resources {
            dsp: 2,
            luts: 20,
            flip_flops: 200,
        };
        let c = a + b;
        assert_eq!(
            c,
            Resources {
                dsp: 3,
                luts: 30,
                flip_flops: 300
            }
        );
        let mut d = a;
        d += b;
        assert_eq!(d, c);
        assert_eq!([a, b].iter().sum::<Resources>(), c);
        assert_eq!([a, b].into_iter().sum::<Resources>(), c);
        assert_eq!(
            std::iter::empty::<Resources>().sum::<Resources>(),
            Resources::default()
        );
        assert_eq!(a.times(3), a + a + a);
        let max = Resources { dsp: u32::MAX, ..a };
        assert_eq!((max + a).dsp, u32::MAX);

        for p in PARTS {
            let whole = Resources {
                dsp: p.dsp_slices,
                luts: p.luts,
                flip_flops: p.flip_flops,
            };
            assert!(whole.fits(p), "{}", p.name);
            assert!(Resources::default().fits(p));
            for over in [
                Resources {
                    dsp: 1,
                    ..Resources::default()
                },
                lut_only(1),
                ff_only(1),
            ] {
                assert!(!(whole + over).fits(p), "{} {over:?}", p.name);
            }
        }
        // The seed's board holds five pipelined q16.16 dot products (60 of 64 slices).
        let lx = part("XC5VLX110T").unwrap();
        let dot = dot_product(q16(), lx.dsp_kind, Build::Pipelined);
        assert!(dot.times(5).fits(lx));
        assert!(!dot.times(6).fits(lx));
    }

    #[test]
    fn units_agree_with_timing_model() {
        // The dot product's slices are units::DotProduct's for both implementations.
        for format in Format::all().filter(|f| matches!(f, Format::Fixed(_))) {
            for imp in Implementation::ALL {
                assert_eq!(
                    dot_product(format, DspKind::Dsp48e, imp.into()).dsp,
                    units::DotProduct::new(format, imp).dsp48e_slices(),
                    "{format} {imp}"
                );
            }
            assert_eq!(
                multiplier(format, DspKind::Dsp48e, Build::Registered).dsp,
                units::Multiplier::new(format).dsp48e_slices()
            );
        }
    }

    #[test]
    fn q16_16_figures() {
        let q = q16();
        assert_eq!(multiplier(q, DspKind::Dsp48e, Build::Registered).dsp, 4);
        // One 64-bit column adder, unregistered / registered.
        assert_eq!(
            multiplier(q, DspKind::Dsp48e, Build::Combinational),
            Resources {
                dsp: 4,
                luts: 64,
                flip_flops: 0
            }
        );
        assert_eq!(
            multiplier(q, DspKind::Dsp48e, Build::Registered),
            Resources {
                dsp: 4,
                luts: 64,
                flip_flops: 64
            }
        );
        assert_eq!(
            scale3(q, DspKind::Dsp48e1, Build::Pipelined),
            Resources {
                dsp: 12,
                luts: 3 * 64 + 3 * 64,
                flip_flops: 3 * 64 + 3 * 64
            }
        );
        // Small widths: one slice, sums absorbed by the post-adder.
        assert_eq!(
            fixed_dot_product(16, DspKind::Dsp48e, Build::Pipelined),
            Resources {
                dsp: 3,
                luts: 0,
                flip_flops: 0
            }
        );
        // q32.32 on 25 x 18: 3 x 4 slices; column k = 2, 3 wait 1 and 2 extra stages.
        let w64 = multiplier(
            Format::Fixed(FixedFormat::Q32_32),
            DspKind::Dsp48e,
            Build::Registered,
        );
        assert_eq!(w64.dsp, 12);
        assert_eq!(w64.luts, 2 * 128);
        assert_eq!(w64.flip_flops, 2 * 128 + 3 * (1 + 2) * 43);
        assert_eq!(
            divider(q, Build::Combinational),
            Resources {
                dsp: 0,
                luts: 32 * 33 + 128,
                flip_flops: 0
            }
        );
        assert_eq!(
            divider(q, Build::Iterative),
            Resources {
                dsp: 0,
                luts: 33 + 33 + 6 + 128,
                flip_flops: 97 + 6 + 1 + 128
            }
        );
        assert_eq!(
            sqrt(q, Build::Pipelined),
            Resources {
                dsp: 0,
                luts: 32 * 34,
                flip_flops: 32 * 98 + 96
            }
        );
    }

    #[test]
    fn float_multiplier_uses_fewer_dsps_than_q16_16() {
        for kind in DspKind::ALL {
            let f = multiplier(Format::F32, kind, Build::Registered).dsp;
            let q = multiplier(q16(), kind, Build::Registered).dsp;
            assert!(f < q, "{kind}: f32 {f}, q16.16 {q}");
        }
        // The tiling rule on the f32 significand (24 bits and a sign) gives 2 slices, the
        // core 3; on f64 (54 bits) 12 against the core's 11: within one slice.
        for (format, sig) in [(Format::F32, 25), (Format::F64, 54)] {
            let rule = dsp_slices(DspKind::Dsp48e1, sig, sig);
            let core = multiplier(format, DspKind::Dsp48e1, Build::Pipelined).dsp;
            assert!(
                rule.abs_diff(core) <= 1,
                "{format}: rule {rule}, core {core}"
            );
        }
        assert_eq!(dsp_slices(DspKind::Dsp48e, 25, 25), 2);
    }

    #[test]
    fn floating_point_costs_fabric() {
        let fixed_add = add_unit(q16());
        assert_eq!(fixed_add, adder(32));
        for build in Build::ALL {
            for unit in [divider(Format::F32, build), sqrt(Format::F32, build)] {
                assert!(unit.luts > fixed_add.luts, "{build:?} {unit:?}");
            }
        }
        assert!(add_unit(Format::F32).luts > fixed_add.luts);
        assert!(add_unit(Format::F64).luts > add_unit(Format::F32).luts);
        for build in Build::ALL {
            for (f32u, f64u) in [
                (divider(Format::F32, build), divider(Format::F64, build)),
                (sqrt(Format::F32, build), sqrt(Format::F64, build)),
                (
                    dot_product(Format::F32, DspKind::Dsp48e1, build),
                    dot_product(Format::F64, DspKind::Dsp48e1, build),
                ),
            ] {
                assert!(le(f32u, f64u), "{build:?}: {f32u:?} {f64u:?}");
            }
        }
        // Floating-point products are pipelined cores whatever the build.
        assert_eq!(
            multiplier(Format::F32, DspKind::Dsp48e, Build::Combinational),
            multiplier(Format::F32, DspKind::Dsp48e2, Build::Pipelined)
        );
        assert_eq!(
            dot_product(Format::F64, DspKind::Dsp48e1, Build::Pipelined),
            F64_MULTIPLY.times(3) + F64_ADD.times(2)
        );
        assert_eq!(
            scale3(Format::F32, DspKind::Dsp48e1, Build::Registered),
            F32_MULTIPLY.times(3) + F32_ADD.times(3)
        );
    }

    type Estimator = fn(u32, DspKind, Build) -> Resources;

    #[test]
    fn estimators_grow_with_word_length() {
        let estimators: [(&str, Estimator); 5] = [
            ("multiplier", fixed_multiplier),
            ("dot product", fixed_dot_product),
            ("scale3", fixed_scale3),
            ("divider", |w, _, b| fixed_divider(w, b)),
            ("sqrt", |w, _, b| fixed_sqrt(w, b)),
        ];
        for (name, f) in estimators {
            for kind in DspKind::ALL {
                for build in Build::ALL {
                    // q8.8 .. q32.32: widths 16 to 64, and every width between.
                    for w in 8..64 {
                        let (a, b) = (f(w, kind, build), f(w + 1, kind, build));
                        assert!(le(a, b), "{name} {kind} {build:?} W={w}: {a:?} > {b:?}");
                    }
                    assert!(
                        f(16, kind, build) != f(64, kind, build),
                        "{name} {kind} {build:?}"
                    );
                }
            }
        }
        for w in 8..64 {
            assert!(le(adder(w), adder(w + 1)));
            assert!(le(comparator(w), comparator(w + 1)));
            assert!(le(register(w), register(w + 1)));
        }
        // The crate's fixed formats (32 and 64 bits).
        let mut fixed: Vec<Format> = Format::all()
            .filter(|f| matches!(f, Format::Fixed(_)))
            .collect();
        fixed.sort_by_key(|f| f.total_bits());
        for pair in fixed.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            for kind in DspKind::ALL {
                for build in Build::ALL {
                    for (x, y) in [
                        (multiplier(a, kind, build), multiplier(b, kind, build)),
                        (dot_product(a, kind, build), dot_product(b, kind, build)),
                        (scale3(a, kind, build), scale3(b, kind, build)),
                        (divider(a, build), divider(b, build)),
                        (sqrt(a, build), sqrt(b, build)),
                        (add_unit(a), add_unit(b)),
                    ] {
                        assert!(le(x, y), "{a} -> {b} {kind} {build:?}: {x:?} > {y:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn builds_compare() {
        for w in [16, 24, 32, 48, 64] {
            for kind in DspKind::ALL {
                let comb = fixed_dot_product(w, kind, Build::Combinational);
                let reg = fixed_dot_product(w, kind, Build::Registered);
                assert_eq!(comb.flip_flops, 0);
                assert_eq!((comb.dsp, comb.luts), (reg.dsp, reg.luts));
                assert_eq!(
                    fixed_multiplier(w, kind, Build::Combinational).flip_flops,
                    0
                );
                assert_eq!(fixed_scale3(w, kind, Build::Combinational).flip_flops, 0);
                // Iterative: a third of the slices.
                assert_eq!(
                    fixed_dot_product(w, kind, Build::Iterative).dsp * 3,
                    fixed_dot_product(w, kind, Build::Pipelined).dsp
                );
            }
            for f in [fixed_divider, fixed_sqrt] {
                let (comb, it, pipe) = (
                    f(w, Build::Combinational),
                    f(w, Build::Iterative),
                    f(w, Build::Pipelined),
                );
                assert_eq!(comb.flip_flops, 0);
                assert_eq!(f(w, Build::Registered), pipe);
                assert!(
                    it.luts < comb.luts && it.flip_flops < pipe.flip_flops,
                    "W={w}"
                );
                assert_eq!(comb.luts, pipe.luts);
                assert_eq!((comb.dsp, it.dsp, pipe.dsp), (0, 0, 0));
            }
        }
        assert_eq!(Build::from(Implementation::Pipelined), Build::Pipelined);
        assert_eq!(Build::from(Implementation::Iterative), Build::Iterative);
    }

    #[test]
    fn fabric_rules() {
        assert_eq!(
            adder(33),
            Resources {
                dsp: 0,
                luts: 33,
                flip_flops: 0
            }
        );
        assert_eq!(comparator(33).luts, 17);
        assert_eq!(comparator(32).luts, 16);
        assert_eq!(register(7).flip_flops, 7);
        assert_eq!(register(7).luts, 0);
    }
}
