//! Write the synthetic box dataset (`fastgrasp-grasps/1` layout) for smoke runs of the CLI:
//! `cargo run --release -p fastgrasp-cvae --example fixture_dataset -- DIR [objects] [grasps]`.

fn main() {
    let mut args = std::env::args().skip(1);
    let Some(dir) = args.next() else {
        eprintln!("usage: fixture_dataset DIR [objects=10] [grasps=32]");
        std::process::exit(2);
    };
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(10);
    let k: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(32);
    let objs = fastgrasp_cvae::fixture::box_objects(n, k, 2048, 0);
    if let Err(e) = fastgrasp_cvae::dataset::write_dataset(std::path::Path::new(&dir), &objs) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
    eprintln!("wrote {n} objects x {k} grasps to {dir}");
}
