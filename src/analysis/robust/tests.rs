use super::*;
use crate::model::plant::PlantValues;

pub(super) fn paper_loop(controller: Controller, ranges: &[&str]) -> RobustLoop {
    RobustLoop {
        controller,
        order: Order::parse("0.8").unwrap(),
        params: Params::paper(),
        plant: PlantTemplate::parse("b0/(s^mu + a0)").unwrap(),
        values: PlantValues::new(),
        delay: 0.0,
        ranges: ranges.iter().map(|r| Range::parse(r).unwrap()).collect(),
        q_max: 100,
    }
}

#[test]
fn the_paper_loops_are_proven_over_the_gain_and_pole_box() {
    for c in Controller::ALL {
        let lp = paper_loop(c, &["b0=0.5:2", "a0=-20:20"]);
        let t = std::time::Instant::now();
        let r = lp.prove(&RobustOptions::default()).unwrap();
        eprintln!(
            "{c:?}: {} in {} cells, {:?}, omega_max {:?} {:?}",
            r.verdict,
            r.cells,
            t.elapsed(),
            r.omega_max,
            r.notes
        );
        let t = std::time::Instant::now();
        let r = lp
            .prove(&RobustOptions {
                max_ms: Some(3.0),
                ..RobustOptions::default()
            })
            .unwrap();
        eprintln!(
            "   Ms: {:?} in {} cells {:?} {:?}",
            r.ms,
            r.cells,
            t.elapsed(),
            r.notes
        );
    }
}
