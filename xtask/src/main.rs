use stewart_bumper::*;
fn main() {
    for mm in MassModel::ALL {
        let mut p = Parameters::paper();
        p.mass_model = mm;
        let model = BumperModel::new(p).unwrap();
        println!("{:?} f = {:?}", mm, model.modes.frequencies_hz().as_slice());
        println!("zeta = {:?}", model.modes.damping_ratio.as_slice());
        println!("lengths {:?}", model.hexapod.lengths);
        for kappa in [std::f64::consts::FRAC_PI_4, 1.0] {
            for st in StageThree::ALL {
                for axis in Axis::ALL {
                    let pulse = HalfSinePulse::table3(axis, kappa);
                    for method in Method::ALL {
                        let mut s = RunSettings {
                            stage_three: st,
                            ..Default::default()
                        };
                        s.solver.method = method;
                        let t = std::time::Instant::now();
                        let r = simulate(&model, &pulse, &s).unwrap();
                        let i = axis.index();
                        println!("{mm:?} k={kappa:.3} {st:?} {axis:?} {method:?}: peak {:.3} g SAR {:.3}% stroke {:.1} mm  steps {} {:?}", r.peaks.load_acceleration[i]/STANDARD_GRAVITY, 100.0*r.peaks.load_acceleration[i]/pulse.triangle_peak(), r.peaks.stroke*1e3, r.stats.steps, t.elapsed());
                    }
                }
            }
        }
    }
}
