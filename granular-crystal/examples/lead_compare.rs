//! Compares the old leading-pulse definition (first local max >= 0.5 of the record's max) with
//! the distinct-pulse one at several fixed floors (fractions of the striker's peak acceleration),
//! on the free ideal crystals' sensor traces.
use granular_crystal::analysis::pulse::{leading_pulse_in_box, magnitude};
use granular_crystal::model::assemble::assemble;
use granular_crystal::model::scene::{SYSTEMS, Scene};
use granular_crystal::model::timestep::peak_overlap;
use granular_crystal::run::crystal::run_crystal;

fn old(t: &[f64], m: &[f64]) -> Option<(f64, usize)> {
    let g = m.iter().cloned().fold(0.0, f64::max);
    let i = (1..m.len() - 1).find(|&i| m[i] >= 0.5 * g && m[i] >= m[i - 1] && m[i] > m[i + 1])?;
    Some((t[i], i))
}

fn main() {
    for (name, _, _) in SYSTEMS {
        let mut sc = Scene::for_system(name).unwrap();
        sc.output.figures = false;
        // The profile lines too: the X8 column, the mid row, the 45° line from X2Y10.
        sc.sensors.extra = (1..=20)
            .map(|y| format!("X8Y{y}"))
            .chain((1..=20).map(|x| format!("X{x}Y10")))
            .chain((0..9).map(|k| format!("X{}Y{}", 2 + k, 10 - k)))
            .collect();
        let s = sc.resolve().unwrap();
        let a = assemble(&s).unwrap();
        let c = a.striker_contact;
        let a0 = c.k * peak_overlap(c.k, c.mu, s.striker_velocity).powf(1.5) / s.striker.mass;
        let run = run_crystal(&s, None, None).unwrap();
        for f in [1e-4, granular_crystal::analysis::pulse::LEAD_FLOOR] {
            let mut same = 0;
            let mut diff = vec![];
            for (k, (ax, ay)) in run.traces.iter().enumerate() {
                let m = magnitude(ax, ay);
                let o = old(&run.times, &m).map(|x| x.0);
                let n = leading_pulse_in_box(&run.times, &m, f * a0);
                let nt = n.map(|p| p.peak_time);
                match (o, nt) {
                    (Some(o), Some(n))
                        if (o - n).abs() <= run.dt * 1.01 * run.scene.sensor_interval as f64 =>
                    {
                        same += 1
                    }
                    _ => diff.push(format!(
                        "{} old {:?} new {:?} ({:?})",
                        s.sensors[k].name,
                        o,
                        nt,
                        n.map(|p| p.peak)
                    )),
                }
            }
            println!(
                "{name} a0 {a0:.0} floor {f}: same {same}/{} {:?}",
                run.traces.len(),
                diff
            );
        }
    }
}
