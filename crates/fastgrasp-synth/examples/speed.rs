//! Synthesis throughput side by side in one run: the same objects and proposals with the
//! optimiser's finite-difference probes evaluated in full (`optimizer.fd_reuse = false`, the
//! reference) and reusing the current evaluation (the default). Both give the same grasps bit
//! for bit (checked here); the figure is valid grasps per core-second (thread CPU time) and the
//! wall time per stage.
//! `cargo run --release -p fastgrasp-synth --example speed -- [PROPOSALS] [NOBJ]`
//! (`OBJECTS=16,193,…` picks train-list indices; default 10 proposals on 6 objects spread over
//! the train list, as the probe).
use fastgrasp_synth::SynthConfig;
use fastgrasp_synth::synth_object::{StageSeconds, synth_object_timed};

fn thread_cpu_s() -> f64 {
    let s = std::fs::read_to_string("/proc/thread-self/stat").unwrap_or_default();
    let rest = s.rfind(')').map(|i| &s[i + 2..]).unwrap_or("");
    let f: Vec<&str> = rest.split_whitespace().collect();
    let t = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (t(11) + t(12)) / 100.0
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(10);
    let nobj: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(6);
    let mut base = SynthConfig::default();
    base.dataset.grasps_per_object = n;
    base.dataset.proposals_per_round = n;
    base.dataset.max_rounds = 1;
    let train: Vec<_> = fastgrasp_objects::default_set(0)
        .expect("default object set")
        .into_iter()
        .filter(|o| o.split == fastgrasp_core::Split::Train)
        .collect();
    let picks: Vec<usize> = match std::env::var("OBJECTS") {
        Ok(s) => s
            .split(',')
            .map(|x| x.trim().parse().expect("index"))
            .collect(),
        Err(_) => (0..nobj).map(|k| k * train.len() / nobj).collect(),
    };
    println!(
        "| mode | proposals | valid | valid % | core-s | valid / core-s | stages (wall s) |\n|---|---|---|---|---|---|---|"
    );
    let mut valid_of = Vec::new();
    let mut rate = Vec::new();
    for (mode, reuse) in [("reference (fd_reuse = false)", false), ("default", true)] {
        let mut cfg = base.clone();
        cfg.optimizer.fd_reuse = reuse;
        let (mut proposals, mut valid, mut secs) = (0usize, 0usize, 0.0);
        let mut st = StageSeconds::default();
        let mut valids = Vec::new();
        for &i in &picks {
            let c0 = thread_cpu_s();
            let (d, s) = synth_object_timed(&train[i], i, &cfg, &|| {}).expect("synthesis");
            secs += thread_cpu_s() - c0;
            st.add(&s);
            proposals += d.len();
            valid += d.valid.iter().filter(|&&v| v == 1).count();
            valids.push(d.valid.clone());
        }
        let stages: Vec<String> = st
            .named()
            .iter()
            .map(|(k, v)| format!("{k} {v:.1}"))
            .collect();
        println!(
            "| {mode} | {proposals} | {valid} | {:.1} | {secs:.1} | {:.3} | {} |",
            100.0 * valid as f64 / proposals.max(1) as f64,
            valid as f64 / secs.max(1e-9),
            stages.join(", ")
        );
        valid_of.push(valids);
        rate.push(valid as f64 / secs.max(1e-9));
    }
    assert_eq!(
        valid_of[0], valid_of[1],
        "fd_reuse changed the outcome: it must give the same grasps bit for bit"
    );
    println!(
        "\nspeed-up (default / reference, valid grasps per core-second): {:.2}x; outcomes identical",
        rate[1] / rate[0]
    );
}
