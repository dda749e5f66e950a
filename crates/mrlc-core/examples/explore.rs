use mrlc_core::*;
fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let (kp, kd, tend, rtol) = (args[0], args[1], args[2], args[3]);
    let model = Preset::paper().with_gains(kp, kd).unwrap().model().unwrap();
    let sc = Scenario {
        end_s: tend,
        ..Scenario::default()
    };
    let opts = SimulationOptions {
        rtol,
        atol: rtol * 1e-2,
        ..Default::default()
    };
    let t = std::time::Instant::now();
    let sim = simulate(&model, &sc, &opts, |_| {}).unwrap();
    let el = t.elapsed();
    let c = classify(&sim, &ClassifierOptions::default());
    println!("{:?} {:?}", el, sim.stats);
    println!("{c:?}");
    let n = sim.extrema.len();
    for e in &sim.extrema[n.saturating_sub(6)..] {
        println!("{e:?}");
    }
}
