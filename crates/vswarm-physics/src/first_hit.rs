//! The first collider an IR ray hits among the few near its robot: the answer of rapier's scene
//! query, without walking the whole arena's tree for each of a robot's 21 rays.

use rapier2d_f64::prelude::*;

/// The shortcut cannot vouch that its answer is the tree's: the ray needs the whole tree.
#[derive(Debug, PartialEq, Eq)]
pub(crate) struct Undecided;

/// The collider `ray` hits first within `range` among `candidates`, and the distance: what
/// `query.cast_ray(ray, range, true)` gives whenever every collider the ray can hit within
/// `range` is a candidate.
///
/// The tree's walk casts the ray on each leaf whose box the ray enters before the best hit so far
/// and keeps a hit only if it is nearer; the ray's distance to a shape does not depend on the
/// limit it is cast with. So the tree finds the nearest hit among the candidates whose box the ray
/// enters within `range`, unless a shape is hit before its box is entered (a box the tree could
/// prune by) or two shapes are hit at exactly the nearest distance (the tree keeps the one it meets
/// first): those rays are [`Undecided`].
pub(crate) fn first_hit_among(
    query: &QueryPipeline,
    candidates: &[ColliderHandle],
    ray: &Ray,
    range: f64,
) -> Result<Option<(ColliderHandle, f64)>, Undecided> {
    let mut best: Option<(ColliderHandle, f64)> = None;
    let mut tied = false;
    for &handle in candidates {
        let Some(leaf) = query.bvh.leaf_node(handle.into_raw_parts().0) else {
            continue;
        };
        let entry = leaf.cast_ray(ray, range);
        if entry >= range {
            continue;
        }
        let Some(collider) = query.colliders.get(handle) else {
            continue;
        };
        if !query.filter.test(query.bodies, handle, collider) {
            continue;
        }
        let Some(distance) = collider
            .shape()
            .cast_ray(collider.position(), ray, range, true)
        else {
            continue;
        };
        if distance >= range {
            continue;
        }
        if distance < entry {
            return Err(Undecided);
        }
        match best {
            Some((_, nearest)) if distance > nearest => {}
            Some((_, nearest)) if distance == nearest => tied = true,
            _ => {
                best = Some((handle, distance));
                tied = false;
            }
        }
    }
    if tied { Err(Undecided) } else { Ok(best) }
}
