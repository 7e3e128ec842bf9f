#[path = "../tests/common/logs.rs"]
mod logs;
use foadrc::analysis::identify::*;
fn main() {
    let plant = "k/(a1*s^alpha + a2*s^beta + 1)";
    let truth = [("k", 3.2), ("a1", 0.05), ("alpha", 1.6), ("a2", 0.9), ("beta", 0.7)];
    let (step, _) = logs::log(plant, &truth, 0.015, &[1.0; 1000], 500.0, 0.01, 3);
    let mut dev = vec![0.0; 100];
    dev.extend(logs::prbs(1400, 25, 4).iter().map(|v| 0.5 * v));
    let (d, _) = logs::log(plant, &truth, 0.015, &dev, 500.0, 0.01, 4);
    let prbs = TimeData::new(d.t, dev.iter().map(|v| v + 0.5).collect(), d.y.iter().map(|v| v + 3.0).collect()).unwrap();
    let o = Options { model: "two-term".into(), ..Options::default() };
    for l in [&step, &prbs] {
        let f = identify(&Data::Time(l.clone()), &o).unwrap();
        println!("single: {} {:?} rms {}", f.initial_state, f.delay_choice, f.rms_residual);
        for e in &f.estimates { println!("  {} {} {:?}", e.name, e.value, e.standard_error); }
    }
    let f = identify_joint(&[step, prbs], &o, None).unwrap();
    println!("joint: {} {:?} rms {}", f.initial_state, f.delay_choice, f.rms_residual);
    for e in &f.estimates { println!("  {} {} {:?}", e.name, e.value, e.standard_error); }
    for l in &f.logs { println!("{:?} {} {}", l.at_rest, l.fit_percent, l.rms_residual);
      if let Some(o) = &l.own { println!("  own {} {}", o.fit_percent, o.rms_residual); for e in &o.estimates { println!("    {} {} {:?}", e.name, e.value, e.standard_error); } } }
    println!("{:?}", f.consistency);
}
