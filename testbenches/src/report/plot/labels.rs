//! Placing point labels on a plot so they overlap neither each other nor the markers.

/// A label's box in pixels: (left, top, right, bottom).
pub type LabelBox = (i32, i32, i32, i32);

/// Width of one label character, pixels.
const CHAR_PX: i32 = 7;
/// Height of a label, pixels.
const LABEL_PX: i32 = 14;
/// Half the side of the square a marker covers, pixels.
const MARKER_HALF_PX: i32 = 6;

/// Greedy placement in pixels: for each label (its anchor point and its text, in order), the
/// first of a few offsets whose box (7 px per character, 14 px high) overlaps no label placed
/// before it nor any marker; the first offset if none is clear. Returns each label's
/// top-left offset from its anchor.
pub fn place_labels(labels: &[((i32, i32), usize)], markers: &[(i32, i32)]) -> Vec<(i32, i32)> {
    let mut placed: Vec<LabelBox> = Vec::new();
    let mut offsets = Vec::with_capacity(labels.len());
    for &((cx, cy), chars) in labels {
        let w = CHAR_PX * chars as i32;
        let candidates = [
            (8, -18),
            (8, 6),
            (-w / 2, -30),
            (-w / 2, 16),
            (8, -34),
            (8, 22),
        ];
        let boxes = candidates.map(|(dx, dy)| (cx + dx, cy + dy, cx + dx + w, cy + dy + LABEL_PX));
        let clear = |b: &LabelBox| {
            !placed
                .iter()
                .any(|q| b.0 < q.2 && q.0 < b.2 && b.1 < q.3 && q.1 < b.3)
                && !markers.iter().any(|m| {
                    m.0 + MARKER_HALF_PX > b.0
                        && m.0 - MARKER_HALF_PX < b.2
                        && m.1 + MARKER_HALF_PX > b.1
                        && m.1 - MARKER_HALF_PX < b.3
                })
        };
        let k = boxes.iter().position(clear).unwrap_or(0);
        placed.push(boxes[k]);
        offsets.push(candidates[k]);
    }
    offsets
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_label_moves_off_a_marker_and_off_an_earlier_label() {
        // Alone: the first offset (right of and above the point).
        assert_eq!(place_labels(&[((100, 100), 4)], &[]), [(8, -18)]);
        // A marker where the first box would be: the second offset.
        assert_eq!(place_labels(&[((100, 100), 4)], &[(115, 88)]), [(8, 6)]);
        // Two labels on one anchor: the second avoids the first.
        assert_eq!(
            place_labels(&[((100, 100), 4), ((100, 100), 4)], &[]),
            [(8, -18), (8, 6)]
        );
    }
}
