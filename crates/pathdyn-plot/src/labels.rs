//! Placing edge labels so that they neither overlap nor leave the plot.
//!
//! A greedy placement in pixels: each label, in the order given, takes the
//! first of a few spots along its edge (the middle first, then towards the
//! ends, each on the edge and just beside it) whose box lies inside the
//! plotting area and comes no closer than [`GAP`] to a box placed before it
//! or blocked beforehand (the legend). A label with no such spot is left out: on a crowded chart a
//! missing label is better than an unreadable pile of them.

/// A box in pixels: left, top, right, bottom (right and bottom exclusive).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rect {
    pub x0: i32,
    pub y0: i32,
    pub x1: i32,
    pub y1: i32,
}

/// Pixels kept free between two labels' boxes.
const GAP: i32 = 2;

impl Rect {
    fn overlaps(&self, o: &Rect) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }

    /// `self` grown by `d` on every side.
    fn grown(&self, d: i32) -> Rect {
        Rect { x0: self.x0 - d, y0: self.y0 - d, x1: self.x1 + d, y1: self.y1 + d }
    }

    fn inside(&self, o: &Rect) -> bool {
        self.x0 >= o.x0 && self.y0 >= o.y0 && self.x1 <= o.x1 && self.y1 <= o.y1
    }
}

/// One label to place: its edge's ends in pixels and its text's size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Label {
    pub a: (i32, i32),
    pub b: (i32, i32),
    pub w: i32,
    pub h: i32,
}

/// Where along an edge a label may sit, in the order tried.
const ALONG: [f64; 5] = [0.5, 0.35, 0.65, 0.2, 0.8];

/// The top-left corner of each label's box, or `None` where it fits nowhere.
pub fn place(labels: &[Label], area: Rect, blocked: &[Rect]) -> Vec<Option<(i32, i32)>> {
    let mut taken: Vec<Rect> = blocked.to_vec();
    labels
        .iter()
        .map(|l| {
            let spot = ALONG.iter().find_map(|&t| {
                let cx = l.a.0 as f64 + t * (l.b.0 - l.a.0) as f64;
                let cy = l.a.1 as f64 + t * (l.b.1 - l.a.1) as f64;
                // Centred on the edge, then just above it, then just below.
                [0.0, -1.0, 1.0].into_iter().find_map(|dy| {
                    let x0 = (cx - l.w as f64 / 2.0).round() as i32;
                    let y0 = (cy - l.h as f64 / 2.0 + dy * l.h as f64).round() as i32;
                    let r = Rect { x0, y0, x1: x0 + l.w, y1: y0 + l.h };
                    (r.inside(&area) && !taken.iter().any(|t| t.overlaps(&r.grown(GAP)))).then_some(r)
                })
            });
            spot.map(|r| {
                taken.push(r);
                (r.x0, r.y0)
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn boxes(labels: &[Label], at: &[Option<(i32, i32)>]) -> Vec<Rect> {
        labels
            .iter()
            .zip(at)
            .filter_map(|(l, p)| p.map(|(x, y)| Rect { x0: x, y0: y, x1: x + l.w, y1: y + l.h }))
            .collect()
    }

    #[test]
    fn placed_labels_do_not_overlap_each_other_or_the_blocked_boxes_and_stay_inside() {
        // Many labels on edges crossing one spot (the crowded middle of a
        // polygons chart), some near the border, a legend in the corner.
        let area = Rect { x0: 100, y0: 50, x1: 900, y1: 650 };
        let legend = Rect { x0: 750, y0: 50, x1: 900, y1: 180 };
        let mut labels = Vec::new();
        let mut seed = 7u64;
        for _ in 0..60 {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let r = |k: u32| ((seed >> k) % 800) as i32;
            labels.push(Label { a: (100 + r(11), 50 + r(23) % 600), b: (500, 350), w: 60 + r(37) % 80, h: 16 });
        }
        let at = place(&labels, area, &[legend]);
        let placed = boxes(&labels, &at);
        assert!(placed.len() >= 10, "only {} of 60 placed", placed.len());
        assert!(placed.len() < 60, "all 60 placed on a crowded chart: overlaps not tested");
        for (i, p) in placed.iter().enumerate() {
            assert!(p.inside(&area), "{p:?} outside");
            assert!(!p.overlaps(&legend), "{p:?} on the legend");
            for q in &placed[..i] {
                assert!(!p.grown(GAP).overlaps(q), "{p:?} overlaps {q:?} or comes within {GAP} px");
            }
        }
    }

    #[test]
    fn labels_with_room_sit_centred_on_their_edges() {
        let area = Rect { x0: 0, y0: 0, x1: 1000, y1: 700 };
        let labels = [
            Label { a: (100, 100), b: (300, 100), w: 80, h: 14 },
            Label { a: (600, 400), b: (600, 600), w: 120, h: 14 },
        ];
        let at = place(&labels, area, &[]);
        assert_eq!(at, vec![Some((160, 93)), Some((540, 493))]);
    }

    #[test]
    fn a_label_that_fits_nowhere_is_left_out() {
        let area = Rect { x0: 0, y0: 0, x1: 100, y1: 100 };
        let wide = Label { a: (10, 50), b: (90, 50), w: 150, h: 14 };
        assert_eq!(place(&[wide], area, &[]), vec![None]);
        // Two labels on the same short edge: the second moves aside or is left out.
        let l = Label { a: (40, 50), b: (60, 50), w: 30, h: 14 };
        let at = place(&[l, l], area, &[]);
        assert_eq!(at[0], Some((35, 43)));
        assert_ne!(at[1], at[0]);
    }
}
