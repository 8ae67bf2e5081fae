//! Finding the latent triangle that holds a latent: a bucket grid over the square, each bucket
//! listing the triangles whose latent bounding box meets it.

use glam::DVec2;

/// Buckets per side.
const BUCKETS: usize = 128;

/// Triangles of a latent triangulation of the square, bucketed for point location.
#[derive(Debug, Clone)]
pub(crate) struct Locator {
    /// `start[b]..start[b + 1]` indexes `items` for bucket `b`.
    start: Vec<u32>,
    items: Vec<u32>,
}

fn bucket_range(lo: f64, hi: f64) -> (usize, usize) {
    let cell = |x: f64| ((x * BUCKETS as f64) as usize).min(BUCKETS - 1);
    (cell(lo), cell(hi))
}

/// The buckets an item spans, `((i0, i1), (j0, j1))`, inclusive.
pub(crate) type BucketRange = ((usize, usize), (usize, usize));

/// Counting sort of `(key, item)` pairs with keys below `keys`: `(start, sorted)`, key `k`'s
/// items at `sorted[start[k]..start[k + 1]]`, in the pairs' order.
pub(crate) fn group(
    keys: usize,
    pairs: impl Iterator<Item = (usize, u32)> + Clone,
) -> (Vec<u32>, Vec<u32>) {
    let mut start = vec![0u32; keys + 1];
    for (k, _) in pairs.clone() {
        start[k + 1] += 1;
    }
    for k in 0..keys {
        start[k + 1] += start[k];
    }
    let mut fill = start.clone();
    let mut sorted = vec![0u32; start[keys] as usize];
    for (k, item) in pairs {
        sorted[fill[k] as usize] = item;
        fill[k] += 1;
    }
    (start, sorted)
}

/// The items of a `buckets × buckets` grid, each item listed in every bucket of its range
/// `((i0, i1), (j0, j1))` (inclusive): `(start, items)`, bucket `b`'s items at
/// `items[start[b]..start[b + 1]]`.
pub(crate) fn bucket_lists(ranges: &[BucketRange], buckets: usize) -> (Vec<u32>, Vec<u32>) {
    // `group` over the ranges' buckets, with the loops written out: the iterator of every
    // (bucket, item) pair, walked twice, took most of the chart's point-location step.
    let keys = buckets * buckets;
    let mut start = vec![0u32; keys + 1];
    for &((i0, i1), (j0, j1)) in ranges {
        for i in i0..=i1 {
            for j in j0..=j1 {
                start[i * buckets + j + 1] += 1;
            }
        }
    }
    for k in 0..keys {
        start[k + 1] += start[k];
    }
    let mut fill = start.clone();
    let mut items = vec![0u32; start[keys] as usize];
    for (t, &((i0, i1), (j0, j1))) in ranges.iter().enumerate() {
        for i in i0..=i1 {
            for j in j0..=j1 {
                let b = i * buckets + j;
                items[fill[b] as usize] = t as u32;
                fill[b] += 1;
            }
        }
    }
    (start, items)
}

/// The barycentric weights of `q` in `triangle` at positions `z`; `None` for a triangle of no
/// area or turned over.
fn barycentric(z: &[DVec2], triangle: &[u32; 3], q: DVec2) -> Option<[f64; 3]> {
    let [a, b, c] = triangle.map(|v| z[v as usize]);
    let area = (b - a).perp_dot(c - a);
    (area > 0.0).then(|| {
        [
            (b - q).perp_dot(c - q) / area,
            (c - q).perp_dot(a - q) / area,
            (a - q).perp_dot(b - q) / area,
        ]
    })
}

impl Locator {
    /// Buckets `triangles` by their latent positions `z`.
    pub fn new(z: &[DVec2], triangles: &[[u32; 3]]) -> Locator {
        let boxes: Vec<BucketRange> = triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|v| z[v as usize]);
                let lo = a.min(b).min(c);
                let hi = a.max(b).max(c);
                (bucket_range(lo.x, hi.x), bucket_range(lo.y, hi.y))
            })
            .collect();
        let (count, items) = bucket_lists(&boxes, BUCKETS);
        Locator {
            start: count,
            items,
        }
    }

    /// The triangles bucketed where `q` lies (clamped into the square).
    fn bucket(&self, q: DVec2) -> &[u32] {
        let q = q.clamp(DVec2::ZERO, DVec2::ONE);
        let (i, _) = bucket_range(q.x, q.x);
        let (j, _) = bucket_range(q.y, q.y);
        let b = i * BUCKETS + j;
        &self.items[self.start[b] as usize..self.start[b + 1] as usize]
    }

    /// The triangle among those bucketed at `key` that holds `q` in the positions `z` (which
    /// may be other positions than the bucketed ones), with its barycentric weights; `None`
    /// where none does.
    pub fn find(
        &self,
        key: DVec2,
        z: &[DVec2],
        triangles: &[[u32; 3]],
        q: DVec2,
    ) -> Option<(u32, [f64; 3])> {
        self.bucket(key).iter().find_map(|&t| {
            let w = barycentric(z, &triangles[t as usize], q)?;
            (w[0].min(w[1]).min(w[2]) >= 0.0).then_some((t, w))
        })
    }

    /// The triangle holding `q` and its barycentric weights; where rounding leaves `q` in no
    /// triangle of its bucket (on an edge, or on the square's border), the triangle of the
    /// bucket it is least outside of, weights clamped and renormalised.
    pub fn locate(&self, z: &[DVec2], triangles: &[[u32; 3]], q: DVec2) -> Option<(u32, [f64; 3])> {
        let q = q.clamp(DVec2::ZERO, DVec2::ONE);
        let mut best: Option<(f64, u32, [f64; 3])> = None;
        for &t in self.bucket(q) {
            let Some(w) = barycentric(z, &triangles[t as usize], q) else {
                continue;
            };
            let worst = w[0].min(w[1]).min(w[2]);
            if worst >= 0.0 {
                return Some((t, w));
            }
            if best.is_none_or(|(s, _, _)| worst > s) {
                best = Some((worst, t, w));
            }
        }
        best.map(|(_, t, w)| {
            let w = w.map(|x| x.max(0.0));
            let s = w[0] + w[1] + w[2];
            (t, w.map(|x| x / s))
        })
    }
}
