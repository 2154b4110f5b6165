//! The interval evaluator encloses the interpreter: on random boxes over every bundled
//! model's dynamics, every point evaluation lies inside the box's intervals; `sin` and
//! `cos` ranges are enclosures and are exact at the extrema.

use eldyn_codegen::bounds::{domain_box, eval_intervals, Domain, Interval};
use eldyn_codegen::expr::{Evaluator, VarKind};
use std::path::{Path, PathBuf};

struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
    /// A random sub-interval of [lo, hi], of any width from tiny to full.
    fn sub_interval(&mut self, lo: f64, hi: f64) -> Interval {
        let w = (hi - lo) * 10f64.powf(self.uniform(-6.0, 0.0));
        let a = self.uniform(lo, hi - w);
        Interval::new(a, a + w)
    }
}

fn descriptions() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/descriptions");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("descriptions directory")
        .map(|e| e.expect("entry").path())
        .filter(|p| {
            // Lagrangian descriptions (not DH tables, not stored bounds).
            eldyn_codegen::DescriptionKind::of(p)
                == Some(eldyn_codegen::DescriptionKind::Lagrangian)
        })
        .collect();
    files.sort();
    files
}

#[test]
fn interval_evaluation_encloses_point_evaluation() {
    for path in descriptions() {
        let mut model = eldyn_codegen::load(&path, "model.toml").expect("load");
        let dynamics = model.dynamics();
        let mut outputs = model.mass.clone();
        for list in [
            &dynamics.dmass,
            &dynamics.christoffel,
            &dynamics.coriolis,
            &dynamics.gravity,
            &dynamics.tau,
        ] {
            outputs.extend(list.iter().copied());
        }
        outputs.push(dynamics.kinetic);
        let graph = &model.graph;
        let domain = domain_box(&model, Domain::Full);
        let mut ev = Evaluator::new(graph, &outputs);
        let mut rng = Rng(42);
        let base = graph.default_assignment();
        let mut checked = 0usize;
        for _ in 0..400 {
            let boxes: Vec<Interval> = graph
                .vars()
                .iter()
                .enumerate()
                .map(|(i, v)| match v.kind {
                    VarKind::Parameter => Interval::point(base[i]),
                    VarKind::Coordinate(c) => {
                        let (lo, hi) = domain[c as usize].unwrap_or((-5.0, 5.0));
                        rng.sub_interval(lo, hi)
                    }
                    _ => rng.sub_interval(-3.0, 3.0),
                })
                .collect();
            let enclosures = eval_intervals(graph, &outputs, &boxes);
            for _ in 0..25 {
                let point: Vec<f64> = boxes.iter().map(|b| rng.uniform(b.lo, b.hi)).collect();
                let values = ev.eval(graph, &point);
                for (k, (v, e)) in values.iter().zip(&enclosures).enumerate() {
                    assert!(
                        e.contains(*v),
                        "{}: output {k} = {v} outside {e:?}",
                        path.display()
                    );
                    checked += 1;
                }
            }
        }
        println!("{}: {checked} enclosures checked", path.display());
    }
}

#[test]
fn trig_enclosures() {
    let mut rng = Rng(7);
    for _ in 0..20_000 {
        let a = rng.uniform(-20.0, 20.0);
        let w = rng.uniform(0.0, 8.0)
            * if rng.uniform(0.0, 1.0) < 0.5 {
                1e-3
            } else {
                1.0
            };
        let x = Interval::new(a, a + w);
        let (s, c) = (x.sin(), x.cos());
        for i in 0..=64 {
            let t = x.lo + (x.hi - x.lo) * i as f64 / 64.0;
            assert!(s.contains(t.sin()), "sin({t}) outside {s:?} for {x:?}");
            assert!(c.contains(t.cos()), "cos({t}) outside {c:?} for {x:?}");
        }
        // Exactness: the bound is 1 exactly when a maximum lies inside, and otherwise
        // within a few ulps of the larger endpoint value.
        let end_max = x.lo.sin().max(x.hi.sin());
        let pi = std::f64::consts::PI;
        let k = ((x.lo - pi / 2.0) / (2.0 * pi)).ceil();
        let has_max = pi / 2.0 + 2.0 * pi * k <= x.hi;
        if has_max {
            assert_eq!(s.hi, 1.0);
        } else {
            assert!(s.hi - end_max < 1e-12, "{x:?}: {} vs {end_max}", s.hi);
        }
    }
}
