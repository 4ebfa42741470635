//! The order of one evaluation, built once: the bodies in blocks of
//! [`BLOCK_BODIES`], and for each block the work whose inputs are complete
//! once the block's kinematics are known.
//!
//! Why: an evaluation in passes (all kinematics, then all elements, then all
//! F, then all of M) streams every body's workspace (u, v, a0, W, J) once per
//! pass. At 1000 wagons that is megabytes beyond the 2 MiB L2, read four or
//! five times, and the time per wagon doubled although the instructions per
//! wagon stay constant. Block by block, a body's workspace is written and
//! read again while it is still in cache. A model of at most one block (a
//! wagon, a short train) runs in exactly the order of the passes.
//!
//! Dependencies: an element needs the kinematics of its bodies, so it runs
//! in the block of its last body; a body's F needs its complete wrench, so
//! it runs in the block of the last element that loads it; a reaction
//! element (rigid contact) needs the complete wrench of its support. An
//! element that loads bodies independently (gravity) but spans several
//! blocks is applied to every body before the blocks.

use std::ops::Range;

/// Bodies per block: a block's workspace and data (about 2 KiB per body
/// for a wagon) stay far below one core's L2.
pub(crate) const BLOCK_BODIES: usize = 64;

/// The work of one block, in evaluation order.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Block {
    /// Bodies whose kinematics (and, if varying, J^T M_b J) are evaluated here.
    pub bodies: Range<usize>,
    /// Ordinary elements, in model order.
    pub elements: Vec<usize>,
    /// Reaction terms (indices of `System::reactions`), in model order.
    pub reactions: Vec<usize>,
    /// Bodies whose wrench is complete here: their share of F.
    pub finished: Vec<usize>,
}

/// See the module documentation.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Schedule {
    /// Non-coupling elements spanning several blocks, applied first.
    pub global: Vec<usize>,
    pub blocks: Vec<Block>,
}

/// What the schedule needs to know of an element.
pub(crate) struct ElementInfo {
    /// Bodies it loads (ground left out).
    pub bodies: Vec<usize>,
    /// False if each body's wrench depends on that body alone (gravity).
    pub couples: bool,
    /// Its support body, if it is a reaction element.
    pub support: Option<usize>,
}

impl Schedule {
    /// The schedule of `n_bodies` bodies and `elements` (model order); the
    /// reaction elements are numbered in model order, as `System::reactions`;
    /// blocks of `size` bodies.
    pub(crate) fn new(n_bodies: usize, elements: &[ElementInfo], size: usize) -> Schedule {
        let size = size.max(1);
        let n_blocks = n_bodies.div_ceil(size).max(1);
        let block_of = |b: usize| b / size;
        let last = |e: &ElementInfo| e.bodies.iter().map(|&b| block_of(b)).max().unwrap_or(0);
        let mut schedule = Schedule {
            global: Vec::new(),
            blocks: (0..n_blocks)
                .map(|k| Block {
                    bodies: k * size..((k + 1) * size).min(n_bodies),
                    ..Block::default()
                })
                .collect(),
        };
        // Block in which each body's wrench from ordinary elements is complete.
        let mut done: Vec<usize> = (0..n_bodies).map(block_of).collect();
        for (i, e) in elements.iter().enumerate() {
            if e.support.is_some() {
                continue;
            }
            let spans = e.bodies.iter().any(|&b| block_of(b) != last(e));
            if !e.couples && spans {
                schedule.global.push(i);
                continue;
            }
            let k = last(e);
            schedule.blocks[k].elements.push(i);
            for &b in &e.bodies {
                done[b] = done[b].max(k);
            }
        }
        let mut r = 0;
        for e in elements {
            let Some(s) = e.support else { continue };
            let k = last(e).max(done[s]).max(block_of(s));
            schedule.blocks[k].reactions.push(r);
            r += 1;
        }
        for (b, &k) in done.iter().enumerate() {
            schedule.blocks[k].finished.push(b);
        }
        schedule
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn element(bodies: &[usize]) -> ElementInfo {
        ElementInfo {
            bodies: bodies.to_vec(),
            couples: true,
            support: None,
        }
    }

    /// One block: every element, reaction and body in model order, as the
    /// pass-by-pass evaluation.
    #[test]
    fn a_small_model_is_one_block_in_model_order() {
        let mut gravity = element(&[0, 1, 2]);
        gravity.couples = false;
        let contact = ElementInfo {
            bodies: vec![1, 2],
            couples: true,
            support: Some(2),
        };
        let s = Schedule::new(3, &[gravity, element(&[0, 1]), contact, element(&[2])], 4);
        assert!(s.global.is_empty());
        assert_eq!(
            s.blocks,
            vec![Block {
                bodies: 0..3,
                elements: vec![0, 1, 3],
                reactions: vec![0],
                finished: vec![0, 1, 2],
            }]
        );
    }

    /// A chain of bodies 0..6 in blocks of 2, links (b, b+1): a link runs with
    /// its second body, a body's F once its last link ran, a contact after its
    /// support's last link, and gravity before everything.
    #[test]
    fn a_chain_runs_each_link_with_its_last_body() {
        let mut gravity = element(&[0, 1, 2, 3, 4, 5]);
        gravity.couples = false;
        let mut elements = vec![gravity];
        elements.extend((0..5).map(|b| element(&[b, b + 1])));
        // A contact on body 0 supported by body 1: body 1's last link is (1, 2).
        elements.push(ElementInfo {
            bodies: vec![0, 1],
            couples: true,
            support: Some(1),
        });
        let s = Schedule::new(6, &elements, 2);
        assert_eq!(s.global, vec![0]);
        let blocks: Vec<_> = s
            .blocks
            .iter()
            .map(|b| {
                (
                    b.bodies.clone(),
                    b.elements.clone(),
                    b.reactions.clone(),
                    b.finished.clone(),
                )
            })
            .collect();
        assert_eq!(
            blocks,
            vec![
                (0..2, vec![1], vec![], vec![0]),
                (2..4, vec![2, 3], vec![0], vec![1, 2]),
                (4..6, vec![4, 5], vec![], vec![3, 4, 5]),
            ]
        );
    }

    /// Every dependency holds whatever the block size: an element after its
    /// bodies' kinematics, a body's F after every element that loads it, a
    /// reaction after its support's wrench.
    #[test]
    fn dependencies_hold_for_every_block_size() {
        // Bodies 0..9; elements with scattered bodies (one spans the model).
        let sets: [&[usize]; 7] = [&[3], &[0, 8], &[4, 5], &[7, 2], &[1], &[6, 7, 8], &[5]];
        let mut elements: Vec<ElementInfo> = sets.iter().map(|b| element(b)).collect();
        elements.push(ElementInfo {
            bodies: vec![5, 6],
            couples: true,
            support: Some(6),
        });
        for size in 1..=10 {
            let s = Schedule::new(9, &elements, size);
            let block_at = |pred: &dyn Fn(&Block) -> bool| s.blocks.iter().position(pred);
            let kin = |b: usize| block_at(&|k: &Block| k.bodies.contains(&b)).unwrap();
            let fin = |b: usize| block_at(&|k: &Block| k.finished.contains(&b)).unwrap();
            let mut seen: Vec<usize> = s.blocks.iter().flat_map(|b| b.elements.clone()).collect();
            seen.sort_unstable();
            assert_eq!(seen, (0..7).collect::<Vec<_>>(), "size {size}");
            for (i, e) in elements.iter().enumerate().take(7) {
                let at = block_at(&|k: &Block| k.elements.contains(&i)).unwrap();
                for &b in &e.bodies {
                    assert!(kin(b) <= at && at <= fin(b), "size {size}, element {i}");
                }
            }
            let r = block_at(&|k: &Block| k.reactions.contains(&0)).unwrap();
            assert!(fin(6) <= r && kin(5) <= r, "size {size}");
            for b in 0..9 {
                assert!(kin(b) <= fin(b));
            }
        }
    }
}
