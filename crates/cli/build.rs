//! Records the code version of the build as `PHANTASIS_CODE_VERSION`: the package version and
//! `git describe --always --dirty --abbrev=12` of the checkout (a clean clone gives the commit;
//! a modified tree adds `-dirty` and a hash of `git diff HEAD`, so two different
//! modifications get different versions), or the package version alone outside a git
//! checkout. Shards, journals and the merge compare it: results of different code are never
//! combined.

use std::path::Path;
use std::process::Command;

fn git(dir: &Path, args: &[&str]) -> Option<String> {
    let out = Command::new("git")
        .args(args)
        .current_dir(dir)
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    Some(String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01B3)
    })
}

fn main() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let package = env!("CARGO_PKG_VERSION");
    let root = dir.join("../..");
    for watched in ["crates", "Cargo.toml", "Cargo.lock"] {
        println!("cargo:rerun-if-changed={}", root.join(watched).display());
    }
    // The checkout's HEAD, index and current branch ref (not every ref of the repository).
    let mut git_paths = vec![
        "HEAD".to_string(),
        "index".to_string(),
        "packed-refs".to_string(),
    ];
    if let Some(branch) = git(dir, &["rev-parse", "--symbolic-full-name", "HEAD"]) {
        git_paths.push(branch);
    }
    for git_path in &git_paths {
        // A watched path that does not exist would re-run this script on every build.
        if let Some(p) = git(dir, &["rev-parse", "--git-path", git_path]) {
            let p = dir.join(p);
            if p.exists() {
                println!("cargo:rerun-if-changed={}", p.display());
            }
        }
    }
    let version = match git(dir, &["describe", "--always", "--dirty", "--abbrev=12"]) {
        Some(described) if described.ends_with("-dirty") => {
            let diff = Command::new("git")
                .args(["diff", "HEAD"])
                .current_dir(dir)
                .output()
                .map(|o| o.stdout)
                .unwrap_or_default();
            format!("{package} ({described}.{:016x})", fnv1a64(&diff))
        }
        Some(described) => format!("{package} ({described})"),
        None => package.to_string(),
    };
    println!("cargo:rustc-env=PHANTASIS_CODE_VERSION={version}");
}
