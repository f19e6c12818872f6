//! Helpers shared by the command-line tests: running the binary, reading its JSON summary,
//! and checking a refusal.
// Each test file uses the helpers it needs.
#![allow(dead_code)]

use std::ffi::OsStr;
use std::path::Path;
use std::process::Output;

use assert_cmd::Command;
use serde_json::Value;

/// The `ridechaos` binary of this build.
pub fn ridechaos() -> Command {
    Command::cargo_bin("ridechaos").expect("binary built")
}

/// Runs `args` in `cwd` and returns the result.
pub fn run_in<S: AsRef<OsStr>>(cwd: &Path, args: &[S]) -> Output {
    ridechaos()
        .current_dir(cwd)
        .args(args)
        .output()
        .expect("runs")
}

/// Runs `cmd`, expects success and returns the JSON object on stdout.
pub fn json_of(cmd: &mut Command) -> Value {
    let out = cmd.output().expect("runs");
    assert!(
        out.status.success(),
        "{cmd:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "stdout of {cmd:?} is not one JSON object ({e}): {}",
            String::from_utf8_lossy(&out.stdout)
        )
    })
}

/// Runs with `args` and `--json`, expects success and returns the JSON object on stdout.
pub fn json(args: &[&str]) -> Value {
    json_of(ridechaos().args(args).arg("--json"))
}

/// Asserts exit code 2, a message naming `what`, and no folder at `out` (when given).
pub fn bad_input(args: &[&str], what: &str, out: Option<&Path>) {
    let output = ridechaos().args(args).output().expect("runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(
        stderr.contains(what),
        "{args:?}: `{stderr}` does not name {what}"
    );
    if let Some(out) = out {
        assert!(!out.exists(), "{args:?} left {}", out.display());
    }
}

/// `dir/manifest.json` lists every other file under `dir` but hidden ones (relative names
/// with `/`), with its size and the XXH64 of its bytes on disk (`ridechaos_io::xxh64`,
/// checked against `xxhsum` in its own tests), and nothing else.
pub fn assert_manifest_lists_every_file(dir: &Path) {
    fn files_under(dir: &Path, prefix: &str, out: &mut Vec<(String, u64, String)>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            let file_name = path.file_name().unwrap().to_str().unwrap();
            let name = format!("{prefix}{file_name}");
            if file_name.starts_with('.') {
                continue;
            } else if path.is_dir() {
                files_under(&path, &format!("{name}/"), out);
            } else if name != "manifest.json" {
                let bytes = std::fs::read(&path).unwrap();
                let hash = format!("{:016x}", ridechaos_io::xxh64(&bytes));
                out.push((name, bytes.len() as u64, hash));
            }
        }
    }
    let manifest: Value =
        serde_json::from_slice(&std::fs::read(dir.join("manifest.json")).unwrap()).unwrap();
    let listed: Vec<(String, u64, String)> = manifest["files"]
        .as_array()
        .unwrap_or_else(|| panic!("{}: no files in {manifest}", dir.display()))
        .iter()
        .map(|f| {
            (
                f["name"].as_str().unwrap().to_string(),
                f["size_bytes"].as_u64().unwrap(),
                f["xxh64"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    let mut on_disk = Vec::new();
    files_under(dir, "", &mut on_disk);
    on_disk.sort();
    assert_eq!(listed, on_disk, "{}", dir.display());
}

/// What `ridechaos args` writes to a terminal: the command runs with its stdout and stderr
/// on a pseudo-terminal (through cargo's runner when there is one, as under emulation), and
/// must succeed.
#[cfg(target_os = "linux")]
pub fn on_a_terminal(args: &[&str]) -> String {
    use assert_cmd::cargo::CommandCargoExt;
    use rustix::pty::{grantpt, openpt, ptsname, unlockpt, OpenptFlags};
    use std::io::Read;
    use std::process::Stdio;

    let master = openpt(OpenptFlags::RDWR | OpenptFlags::NOCTTY).expect("a pseudo-terminal");
    grantpt(&master).expect("grantpt");
    unlockpt(&master).expect("unlockpt");
    let name = ptsname(&master, Vec::new()).expect("ptsname");
    let terminal = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .open(name.to_str().expect("a UTF-8 path"))
        .expect("the terminal's other end");
    let mut command = std::process::Command::cargo_bin("ridechaos").expect("binary built");
    command
        .args(args)
        .stdin(Stdio::null())
        .stdout(terminal.try_clone().expect("a second descriptor"))
        .stderr(terminal);
    let mut child = command.spawn().expect("runs");
    // Only the child holds the terminal now, so reading ends when it exits.
    drop(command);
    let mut master = std::fs::File::from(master);
    let mut shown = Vec::new();
    let mut buffer = [0u8; 4096];
    // Linux reports the end of a terminal whose every holder closed it as an error (EIO).
    while let Ok(n @ 1..) = master.read(&mut buffer) {
        shown.extend_from_slice(&buffer[..n]);
    }
    let status = child.wait().expect("ends");
    let shown = String::from_utf8_lossy(&shown).into_owned();
    assert!(status.success(), "{args:?}: {status}: {shown}");
    shown
}
