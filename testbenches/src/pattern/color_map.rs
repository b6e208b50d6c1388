//! Colour maps: POV-Ray 3.7's blend-map search and interpolation for `color_map`, the list
//! colours of block patterns, and the maps POV-Ray uses when a pigment gives none.

use super::Pattern;

/// A colour as POV-Ray carries it: red, green, blue, filter, transmit.
pub type Color5 = [f64; 5];

/// A `color_map`: positions with colours, in the order given (POV-Ray does not sort them; its
/// search assumes ascending positions).
#[derive(Clone, Debug, PartialEq)]
pub struct ColorMap {
    entries: Vec<(f64, Color5)>,
}

const fn rgb(r: f64, g: f64, b: f64) -> Color5 {
    [r, g, b, 0.0, 0.0]
}

// Default maps, data from POV-Ray 3.7, pigment.cpp.
const GRAY: [(f64, Color5); 2] = [(0.0, rgb(0.0, 0.0, 0.0)), (1.0, rgb(1.0, 1.0, 1.0))];
const BOZO: [(f64, Color5); 6] = [
    (0.4, rgb(1.0, 1.0, 1.0)),
    (0.4, rgb(0.0, 1.0, 0.0)),
    (0.6, rgb(0.0, 1.0, 0.0)),
    (0.6, rgb(0.0, 0.0, 1.0)),
    (0.8, rgb(0.0, 0.0, 1.0)),
    (0.8, rgb(1.0, 0.0, 0.0)),
];
const WOOD: [(f64, Color5); 2] = [
    (0.6, rgb(0.666, 0.312, 0.2)),
    (0.6, rgb(0.4, 0.1333, 0.066)),
];
const MANDEL: [(f64, Color5); 5] = [
    (0.001, rgb(0.0, 0.0, 0.0)),
    (0.001, rgb(0.0, 1.0, 1.0)),
    (0.012, rgb(1.0, 1.0, 0.0)),
    (0.015, rgb(1.0, 0.0, 1.0)),
    (0.1, rgb(0.0, 1.0, 1.0)),
];
const AGATE: [(f64, Color5); 6] = [
    (0.0, rgb(1.0, 1.0, 1.0)),
    (0.5, rgb(0.95, 0.75, 0.5)),
    (0.5, rgb(0.9, 0.7, 0.5)),
    (0.6, rgb(0.9, 0.7, 0.4)),
    (0.6, rgb(1.0, 0.7, 0.4)),
    (1.0, rgb(0.6, 0.3, 0.0)),
];
const RADIAL: [(f64, Color5); 4] = [
    (0.0, rgb(0.0, 1.0, 1.0)),
    (0.333, rgb(1.0, 1.0, 0.0)),
    (0.666, rgb(1.0, 0.0, 1.0)),
    (1.0, rgb(0.0, 1.0, 1.0)),
];
const MARBLE: [(f64, Color5); 3] = [
    (0.0, rgb(0.9, 0.8, 0.8)),
    (0.9, rgb(0.9, 0.08, 0.08)),
    (0.9, rgb(0.0, 0.0, 0.0)),
];
const BRICK: [(f64, Color5); 2] = [(0.0, rgb(0.5, 0.5, 0.5)), (1.0, rgb(0.6, 0.15, 0.15))];
/// Hexagon's default; checker's default is its first two entries.
const HEX: [(f64, Color5); 3] = [
    (0.0, rgb(0.0, 0.0, 1.0)),
    (1.0, rgb(0.0, 1.0, 0.0)),
    (2.0, rgb(1.0, 0.0, 0.0)),
];

impl ColorMap {
    /// A map from `(position, colour)` entries. Positions are rounded to single precision, as
    /// POV-Ray stores them, so values on an entry compare equal as they do in POV-Ray.
    pub fn new(entries: Vec<(f64, Color5)>) -> Self {
        ColorMap {
            entries: entries
                .into_iter()
                .map(|(v, c)| (v as f32 as f64, c))
                .collect(),
        }
    }

    /// The entries (positions rounded to single precision).
    pub fn entries(&self) -> &[(f64, Color5)] {
        &self.entries
    }

    /// The map POV-Ray 3.7 uses for `pattern` when the pigment has no `color_map`: bozo,
    /// marble, wood, agate, radial, brick, checker and hexagon have their own; every other
    /// pattern (spotted and granite included) gets black to white.
    pub fn default_for(pattern: &Pattern) -> Self {
        let e: &[(f64, Color5)] = match pattern {
            Pattern::Bozo => &BOZO,
            Pattern::Brick { .. } => &BRICK,
            Pattern::Wood => &WOOD,
            Pattern::Radial => &RADIAL,
            Pattern::Mandel { .. } => &MANDEL,
            Pattern::Agate { .. } => &AGATE,
            Pattern::Marble => &MARBLE,
            Pattern::Hexagon => &HEX,
            Pattern::Checker => &HEX[..2],
            _ => &GRAY,
        };
        ColorMap::new(e.to_vec())
    }

    /// The list of a block pattern (`checker color A color B`, `hexagon A B C`,
    /// `brick Mortar Brick`): entry `i` at position `i`; entries not given come from the
    /// pattern's default list.
    pub fn block_list(pattern: &Pattern, colours: &[Color5]) -> Self {
        let defaults = ColorMap::default_for(pattern);
        let n = pattern.block_count().max(colours.len());
        let entries = (0..n)
            .map(|i| {
                let c = colours
                    .get(i)
                    .copied()
                    .or_else(|| defaults.entries.get(i).map(|e| e.1))
                    .unwrap_or([0.0; 5]);
                (i as f64, c)
            })
            .collect();
        ColorMap::new(entries)
    }

    /// The colour at `value`, as POV-Ray 3.7 blends it: at or above the last position, the
    /// last colour; otherwise the first entry whose position is not below `value` and the one
    /// before it, interpolated linearly (clamping to the first colour below the first
    /// position). Where two entries share a position the colour jumps there, taking the
    /// earlier entry's colour at exactly that value.
    pub fn lookup(&self, value: f64) -> Color5 {
        let e = &self.entries;
        let Some(last) = e.last() else {
            return [0.0; 5];
        };
        let (prev, cur) = if value >= last.0 {
            (e.len() - 1, e.len() - 1)
        } else {
            let mut prev = 0;
            let mut cur = 0;
            while value > e[cur].0 {
                prev = cur;
                cur += 1;
            }
            if value == e[cur].0 {
                (cur, cur)
            } else {
                (prev, cur)
            }
        };
        if prev == cur {
            return e[cur].1;
        }
        let (p0, c0) = e[prev];
        let (p1, c1) = e[cur];
        let f = (value - p0) / (p1 - p0);
        let mut out = [0.0; 5];
        for (i, o) in out.iter_mut().enumerate() {
            *o = c0[i] + f * (c1[i] - c0[i]);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Color5, b: Color5) -> bool {
        a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-6)
    }

    #[test]
    fn interpolates_and_clamps() {
        let m = ColorMap::new(vec![
            (0.25, [1.0, 0.0, 0.0, 0.0, 0.0]),
            (0.75, [0.0, 0.0, 1.0, 0.5, 0.25]),
        ]);
        assert_eq!(m.lookup(0.0), [1.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!(m.lookup(0.25), [1.0, 0.0, 0.0, 0.0, 0.0]);
        assert!(close(m.lookup(0.5), [0.5, 0.0, 0.5, 0.25, 0.125]));
        assert_eq!(m.lookup(0.75), [0.0, 0.0, 1.0, 0.5, 0.25]);
        assert_eq!(m.lookup(1.0), [0.0, 0.0, 1.0, 0.5, 0.25]);
    }

    #[test]
    fn shared_positions_make_sharp_steps() {
        let m = ColorMap::default_for(&Pattern::Bozo);
        let white = [1.0, 1.0, 1.0, 0.0, 0.0];
        let green = [0.0, 1.0, 0.0, 0.0, 0.0];
        let blue = [0.0, 0.0, 1.0, 0.0, 0.0];
        let red = [1.0, 0.0, 0.0, 0.0, 0.0];
        assert_eq!(m.lookup(0.1), white);
        assert_eq!(m.lookup(0.4f32 as f64), white);
        assert_eq!(m.lookup(0.5), green);
        assert_eq!(m.lookup(0.7), blue);
        assert_eq!(m.lookup(0.9), red);
        // Marble: pinkish white to red over [0, 0.9], black above.
        let marble = ColorMap::default_for(&Pattern::Marble);
        assert!(close(marble.lookup(0.45), [0.9, 0.44, 0.44, 0.0, 0.0]));
        assert_eq!(marble.lookup(0.95), [0.0; 5]);
    }

    #[test]
    fn default_gray_and_block_lists() {
        let g = ColorMap::default_for(&Pattern::Granite);
        assert!(close(g.lookup(0.3), [0.3, 0.3, 0.3, 0.0, 0.0]));
        let c = ColorMap::default_for(&Pattern::Checker);
        assert_eq!(c.lookup(0.0), [0.0, 0.0, 1.0, 0.0, 0.0]);
        assert_eq!(c.lookup(1.0), [0.0, 1.0, 0.0, 0.0, 0.0]);
        let white = [1.0; 5];
        let l = ColorMap::block_list(&Pattern::Hexagon, &[white]);
        assert_eq!(l.lookup(0.0), white);
        assert_eq!(l.lookup(1.0), [0.0, 1.0, 0.0, 0.0, 0.0]);
        assert_eq!(l.lookup(2.0), [1.0, 0.0, 0.0, 0.0, 0.0]);
    }
}
