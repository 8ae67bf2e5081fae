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

/// `x` truncated and clamped into `0..n` (`1 ≤ n ≤ i32::MAX`; 0 for NaN): the floor for
/// `x ≥ 0`, as `(x as usize).min(n - 1)` is, through `i32`, whose saturating conversion takes
/// a few instructions on x86-64 where `usize`'s takes a dozen or more (the cell and bucket
/// lookups of the warps and of point location make it millions of times a chart).
pub(crate) fn clamped_index(x: f64, n: usize) -> usize {
    (x as i32).clamp(0, n as i32 - 1) as usize
}

fn bucket_range(lo: f64, hi: f64) -> (usize, usize) {
    let cell = |x: f64| clamped_index(x * BUCKETS as f64, BUCKETS);
    (cell(lo), cell(hi))
}

/// The buckets an item spans, `((i0, i1), (j0, j1))`, inclusive.
pub(crate) type BucketRange = ((usize, usize), (usize, usize));

/// A counting sort as [`group_by`] runs it: the first pass counts each key's items, the second
/// places them.
pub(crate) struct Sorting {
    start: Vec<u32>,
    fill: Vec<u32>,
    sorted: Vec<u32>,
    placing: bool,
}

impl Sorting {
    /// Item `item` under key `key`.
    pub fn push(&mut self, key: usize, item: u32) {
        if self.placing {
            self.sorted[self.fill[key] as usize] = item;
            self.fill[key] += 1;
        } else {
            self.start[key + 1] += 1;
        }
    }
}

/// Counting sort of the `(key, item)` pairs that `walk` pushes (twice, the same each time), with
/// keys below `keys`: `(start, sorted)`, key `k`'s items at `sorted[start[k]..start[k + 1]]`, in
/// the order pushed.
pub(crate) fn group_by(keys: usize, walk: impl Fn(&mut Sorting)) -> (Vec<u32>, Vec<u32>) {
    let mut sorting = Sorting {
        start: vec![0u32; keys + 1],
        fill: Vec::new(),
        sorted: Vec::new(),
        placing: false,
    };
    walk(&mut sorting);
    for k in 0..keys {
        sorting.start[k + 1] += sorting.start[k];
    }
    sorting.fill = sorting.start.clone();
    sorting.sorted = vec![0u32; sorting.start[keys] as usize];
    sorting.placing = true;
    walk(&mut sorting);
    (sorting.start, sorting.sorted)
}

/// [`group_by`] of the pairs of an iterator.
pub(crate) fn group(
    keys: usize,
    pairs: impl Iterator<Item = (usize, u32)> + Clone,
) -> (Vec<u32>, Vec<u32>) {
    group_by(keys, |sorting| {
        for (k, item) in pairs.clone() {
            sorting.push(k, item);
        }
    })
}

/// The items of a `buckets × buckets` grid, each item listed in every bucket of its range
/// `((i0, i1), (j0, j1))` (inclusive): `(start, items)`, bucket `b`'s items at
/// `items[start[b]..start[b + 1]]`.
pub(crate) fn bucket_lists(ranges: &[BucketRange], buckets: usize) -> (Vec<u32>, Vec<u32>) {
    // The loops written out rather than an iterator of every (bucket, item) pair: walked twice,
    // that iterator took most of the chart's point-location step.
    group_by(buckets * buckets, |sorting| {
        for (t, &((i0, i1), (j0, j1))) in ranges.iter().enumerate() {
            for i in i0..=i1 {
                for j in j0..=j1 {
                    sorting.push(i * buckets + j, t as u32);
                }
            }
        }
    })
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

#[cfg(test)]
mod tests {
    use super::clamped_index;

    #[test]
    fn clamped_index_is_the_saturating_usize_floor_it_replaces() {
        let mut xs = vec![
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            -1e300,
            1e300,
            -0.0,
        ];
        for k in -2000..2000 {
            let x = f64::from(k) * 0.0731;
            xs.extend([x, x.next_up(), x.next_down()]);
        }
        for n in [1, 32, 128] {
            for &x in &xs {
                assert_eq!(clamped_index(x, n), (x as usize).min(n - 1), "{x} {n}");
            }
        }
    }
}
