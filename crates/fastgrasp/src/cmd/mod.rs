//! Subcommand modules: each has `Args` (clap) and `run(Args) -> anyhow::Result<Output>`.

pub mod cvae;
pub mod demo;
pub mod deploy;
pub mod device;
pub mod eval;
pub mod grasp;
pub mod objects;
pub mod ppo;
pub mod reach;
pub mod record;
pub mod sim;
pub mod synth;
pub mod tables;
pub mod tables_train;
pub mod train;

/// The one overwrite rule of every command (README "Existing outputs"): a command never
/// replaces a file or a result folder it did not make in the same run unless `--force` is
/// given (continuing a run with `--resume` is the other way in). `flag` names the option.
pub fn refuse_existing(path: &std::path::Path, force: bool, flag: &str) -> anyhow::Result<()> {
    if path.exists() && !force {
        anyhow::bail!(
            "{flag} {} already exists; pass --force to replace it or choose another path",
            path.display()
        );
    }
    Ok(())
}

/// The same for a result folder: refused when it holds any of `markers` (the files the
/// command writes there).
pub fn refuse_existing_dir(
    dir: &std::path::Path,
    markers: &[&str],
    force: bool,
    flag: &str,
    what: &str,
) -> anyhow::Result<()> {
    if force {
        return Ok(());
    }
    if let Some(m) = markers.iter().find(|m| dir.join(m).exists()) {
        anyhow::bail!(
            "{flag} {} already holds {what} ({m}); pass --force to replace it or choose another folder",
            dir.display()
        );
    }
    Ok(())
}

/// `--force`: remove each of `names` (files or folders) under `dir` that exists, so the run
/// about to start replaces the old one's outputs instead of mixing with them.
pub fn remove_outputs(dir: &std::path::Path, names: &[&str]) -> anyhow::Result<()> {
    use anyhow::Context;
    for f in names {
        let p = dir.join(f);
        if p.is_dir() {
            std::fs::remove_dir_all(&p)
        } else if p.exists() {
            std::fs::remove_file(&p)
        } else {
            Ok(())
        }
        .with_context(|| format!("--force: removing {}", p.display()))?;
    }
    Ok(())
}

/// What a subcommand returns: a human summary (stderr) and the JSON object (last stdout line).
pub struct Output {
    pub json: bool,
    pub human: String,
    pub value: serde_json::Value,
}

/// Print a command's output: human text to stderr, then the JSON line when asked.
pub fn emit(out: &Output) {
    if !out.human.is_empty() {
        eprintln!("{}", out.human);
    }
    if out.json {
        println!("{}", out.value);
    } else if out.human.is_empty() {
        println!("{:#}", out.value);
    }
}

/// A progress bar on stderr (hidden when stderr is not a terminal).
pub fn progress(len: u64, what: &str) -> indicatif::ProgressBar {
    let pb = indicatif::ProgressBar::new(len);
    pb.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} {msg} (ETA {eta})",
        )
        .expect("static template")
        .progress_chars("=> "),
    );
    pb.set_message(what.to_string());
    pb
}
