//! The `paper` algorithm: the paper's strip selection for arbitrary topology (3.2.2), kept for
//! comparison with the others.
//!
//! 1. Orange peel: breadth-first levels ("rings") of mesh *vertices* from the boundary, or from
//!    a seed face's vertices on a closed part (Taubin and Rossignac); a face's ring is the lowest
//!    level of its vertices; a connection weighs 0 inside a ring and 1 across.
//! 2. G_A: Kruskal over the weight-0 connections, each union accepted only when the joined strip
//!    still unfolds without overlap and fits the sheet (the paper's "unfold and split invalid
//!    chains", done as the tree grows, so a strip is split exactly where it stops being valid).
//! 3. G_B: the same over E_C \ E_A, then each connection of E_A added back when it joins two
//!    different trees of G_B and the joined strip passes the same checks.
//! 4. Repair: a connection still folded by neither layer is offered to A, then to B, under the
//!    same rule, so strips split for the sheet lose as little coverage as possible.

use crate::mesh::Mesh;
use crate::stage::dual::{ConnectionId, DualGraph};

use super::peel::face_rings;
use super::sets::finish;
use super::sheet::{TooLarge, patch_rules, singletons};
use super::{Algorithm, StripOptions, StripSets};

/// The paper's algorithm (3.2.2), as described at the top of this module.
pub(super) fn select_paper(
    mesh: &Mesh,
    dual: &DualGraph,
    options: &StripOptions,
) -> Result<StripSets, TooLarge> {
    let rules = patch_rules(mesh, options);
    let singletons = |mesh| singletons(mesh, dual, rules);

    let rings = face_rings(mesh, dual, options.seed_face.as_slice(), true);
    let n = dual.connections.len();
    let mut folded = [vec![false; n], vec![false; n]];

    // G_A: Kruskal over the weight-0 (same ring) connections.
    let mut a = singletons(mesh)?;
    for (id, connection) in dual.connections.iter().enumerate() {
        let [f, g] = connection.faces;
        if rings[f.index()] == rings[g.index()] && a.try_join(ConnectionId(id as u32)) {
            folded[0][id] = true;
        }
    }

    // G_B: E_C \ E_A, then E_A added back one by one.
    let mut b = singletons(mesh)?;
    let [in_a, in_b] = &mut folded;
    for pass_folded_in_a in [false, true] {
        for (id, (&a_folds, b_folds)) in in_a.iter().zip(in_b.iter_mut()).enumerate() {
            if a_folds == pass_folded_in_a && b.try_join(ConnectionId(id as u32)) {
                *b_folds = true;
            }
        }
    }

    // Repair: what neither layer folds, offered to A, then to B.
    for (id, (a_folds, b_folds)) in in_a.iter_mut().zip(in_b.iter_mut()).enumerate() {
        if !*a_folds && !*b_folds {
            let c = ConnectionId(id as u32);
            if a.try_join(c) {
                *a_folds = true;
            } else if b.try_join(c) {
                *b_folds = true;
            }
        }
    }

    Ok(finish(mesh, dual, [&a, &b], folded, Algorithm::Paper))
}
