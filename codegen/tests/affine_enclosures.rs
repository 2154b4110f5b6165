//! Affine enclosures of every bundled model's M, Christoffel symbols, g and τ contain the
//! values at random points of random boxes, are never wider than interval arithmetic's,
//! and on narrow boxes of the deep trees are much narrower; the trigonometric forms of M
//! and g contain the values too and are much narrower over full periods.

use eldyn_codegen::bounds::affine::AffineEvaluator;
use eldyn_codegen::bounds::{Interval, IntervalEvaluator};
use eldyn_codegen::expr::Evaluator;
use std::path::{Path, PathBuf};

/// Deterministic splitmix64 generator.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        let u = ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
}

fn descriptions() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/descriptions");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("descriptions directory")
        .map(|e| e.expect("entry").path())
        .filter(|p| eldyn_codegen::DescriptionKind::of(p).is_some())
        .collect();
    files.sort();
    files
}

#[test]
fn affine_enclosures_contain_the_values_and_beat_intervals() {
    let mut rng = Rng(2026);
    for path in descriptions() {
        let name = path.file_name().unwrap().to_str().unwrap().to_string();
        let mut model = eldyn_codegen::load(&path, &name).expect("load");
        let dynamics = model.dynamics();
        let mut outputs = model.mass.clone();
        outputs.extend(&dynamics.christoffel);
        outputs.extend(&dynamics.gravity);
        outputs.extend(&dynamics.tau);
        let g = &model.graph;
        let noise: Vec<usize> = model
            .q
            .iter()
            .chain(&model.qd)
            .chain(&dynamics.v)
            .chain(&dynamics.a)
            .map(|v| v.index())
            .collect();
        let mut af = AffineEvaluator::new(g, &outputs, &noise);
        let mut ia = IntervalEvaluator::new(g, &outputs);
        let mut pe = Evaluator::new(g, &outputs);
        let base = g.default_assignment();
        let mut narrow_wins = 0usize;
        let mut narrow_total = 0usize;
        let (mut out_af, mut out_ia) = (Vec::new(), Vec::new());
        for trial in 0..60 {
            let w = if trial % 2 == 0 {
                rng.uniform(0.005, 0.05)
            } else {
                rng.uniform(0.05, 1.0)
            };
            let mut bx: Vec<Interval> = base.iter().map(|&x| Interval::point(x)).collect();
            for (k, &v) in noise.iter().enumerate() {
                // Coordinates inside their limits where they have some (rope lengths).
                let c = match model.coordinates.get(k).and_then(|c| c.limits) {
                    Some((lo, hi)) => rng.uniform(lo, (hi - w).max(lo)),
                    None => rng.uniform(-3.0, 3.0),
                };
                bx[v] = Interval::new(c, c + w);
            }
            af.eval_into(g, &bx, &mut out_af);
            ia.eval_into(g, &bx, &mut out_ia);
            for (k, (a, i)) in out_af.iter().zip(&out_ia).enumerate() {
                assert!(
                    a.lo >= i.lo && a.hi <= i.hi,
                    "{name}: output {k} wider than intervals"
                );
            }
            if trial % 2 == 0 {
                let wa: f64 = out_af.iter().map(|x| x.hi - x.lo).sum();
                let wi: f64 = out_ia.iter().map(|x| x.hi - x.lo).sum();
                narrow_total += 1;
                if wa < 0.7 * wi {
                    narrow_wins += 1;
                }
            }
            let mut p = base.clone();
            for _ in 0..20 {
                for &v in &noise {
                    p[v] = rng.uniform(bx[v].lo, bx[v].hi);
                }
                let vals = pe.eval(g, &p);
                for (k, (&x, e)) in vals.iter().zip(&out_af).enumerate() {
                    assert!(
                        e.contains(x),
                        "{name}: output {k} = {x} outside its enclosure {e:?}"
                    );
                }
            }
        }
        println!("{name}: affine narrower by 30 % on {narrow_wins}/{narrow_total} narrow boxes");
        if model.dof() >= 6 {
            assert!(
                narrow_wins * 10 >= narrow_total * 9,
                "{name}: affine forms should win on narrow boxes of a deep tree"
            );
        }
    }
}

#[test]
fn trigonometric_forms_contain_the_values_and_are_narrow_over_full_periods() {
    use eldyn_codegen::bounds::fourier::TrigForms;
    use eldyn_codegen::CoordinateKind;
    let mut rng = Rng(13);
    for path in descriptions() {
        let name = path.file_name().unwrap().to_str().unwrap().to_string();
        let mut model = eldyn_codegen::load(&path, &name).expect("load");
        let dynamics = model.dynamics();
        let g = &model.graph;
        let base = g.default_assignment();
        let vars: Vec<Interval> = base.iter().map(|&x| Interval::point(x)).collect();
        let coords: Vec<usize> = model.q.iter().map(|v| v.index()).collect();
        for (what, outputs) in [("M", &model.mass), ("g", &dynamics.gravity)] {
            let Some(mut forms) = TrigForms::new(g, outputs, &coords, &vars, 50_000_000) else {
                // Prismatic coordinates (the boom crane's rope) are not trigonometric, and a
                // tree of more coordinates than the forms take (a humanoid dropped into the
                // descriptions) is bounded without them.
                assert!(
                    model
                        .coordinates
                        .iter()
                        .any(|c| c.limits.is_some() && c.kind != CoordinateKind::Revolute)
                        || model.dof() > eldyn_codegen::bounds::fourier::MAX_DIMS,
                    "{name}: {what} should have trigonometric forms"
                );
                continue;
            };
            let mut pe = Evaluator::new(g, outputs);
            let mut ia = IntervalEvaluator::new(g, outputs);
            let (mut out, mut out_ia) = (Vec::new(), Vec::new());
            for trial in 0..40 {
                let w = if trial == 0 {
                    2.0 * std::f64::consts::PI
                } else {
                    rng.uniform(0.01, 3.0)
                };
                let bx: Vec<Interval> = coords
                    .iter()
                    .map(|_| {
                        let c = rng.uniform(-3.0, 3.0);
                        Interval::new(c - w / 2.0, c + w / 2.0)
                    })
                    .collect();
                forms.eval_into(&bx, &mut out);
                if trial == 0 && model.dof() >= 6 {
                    let mut full = vars.clone();
                    for (k, &v) in coords.iter().enumerate() {
                        full[v] = bx[k];
                    }
                    ia.eval_into(g, &full, &mut out_ia);
                    let wf: f64 = out.iter().map(|x| x.hi - x.lo).sum();
                    let wi: f64 = out_ia.iter().map(|x| x.hi - x.lo).sum();
                    println!("{name} {what}: full-period width {wf:.3} vs intervals {wi:.3}");
                    // Measured with M from composite inertias: Panda M 52 vs 179,
                    // g 240 vs 447; PUMA M 11 vs 23, g 118 vs 149; UR5 M 17 vs 33.
                    let ratio = if what == "M" { 0.6 } else { 0.9 };
                    assert!(wf < ratio * wi, "{name} {what}: {wf} vs {wi}");
                }
                let mut p = base.clone();
                for _ in 0..25 {
                    for (k, &v) in coords.iter().enumerate() {
                        p[v] = rng.uniform(bx[k].lo, bx[k].hi);
                    }
                    for (k, (&x, e)) in pe.eval(g, &p).iter().zip(&out).enumerate() {
                        assert!(e.contains(x), "{name} {what}[{k}] = {x} outside {e:?}");
                    }
                }
            }
        }
    }
}
