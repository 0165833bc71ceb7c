//! Issue 7, item 7 ("Output files"): `--output` through a temporary file and a rename used to
//! replace a symlink, FIFO or device with a regular file and reset an existing file's mode;
//! `--output -` wrote a file named `-`; Ctrl-C during a large write left the hidden temporary
//! file behind. Each case here runs the binary.

#![cfg(unix)]

use std::os::unix::fs::PermissionsExt;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use nix::sys::signal::{kill, Signal};
use nix::unistd::Pid;

fn fairway_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fairway"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run the fairway binary")
}

#[track_caller]
fn assert_ok(out: &Output) {
    assert!(
        out.status.success(),
        "{:?}: {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The names in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .expect("list")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn dash_writes_the_csv_to_stdout_and_the_summary_to_stderr() {
    let dir = tempfile::tempdir().expect("temporary directory");
    let out = fairway_in(dir.path(), &["simulate", "--output", "-"]);
    assert_ok(&out);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.starts_with("time,inductor.i,capacitor.v\n0,0,0\n"),
        "{stdout}"
    );
    assert_eq!(
        stdout.lines().count(),
        202,
        "header, start and the model file's 200 intervals"
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("simulated `SeriesRLC`"));
    assert!(listing(dir.path()).is_empty(), "no file named `-`");
}

#[test]
fn a_symlink_is_followed_and_kept_and_the_mode_is_kept() {
    let dir = tempfile::tempdir().expect("temporary directory");
    let target = dir.path().join("data").join("result.csv");
    std::fs::create_dir(dir.path().join("data")).expect("mkdir");
    std::fs::write(&target, "old\n").expect("old result");
    std::fs::set_permissions(&target, std::fs::Permissions::from_mode(0o640)).expect("chmod");
    std::os::unix::fs::symlink("data/result.csv", dir.path().join("link.csv")).expect("symlink");
    assert_ok(&fairway_in(
        dir.path(),
        &["simulate", "--output", "link.csv"],
    ));

    let link = std::fs::symlink_metadata(dir.path().join("link.csv")).expect("link");
    assert!(link.file_type().is_symlink(), "the link is still a link");
    let text = std::fs::read_to_string(&target).expect("target");
    assert!(text.starts_with("time,"), "the target was replaced: {text}");
    let mode = std::fs::metadata(&target)
        .expect("target")
        .permissions()
        .mode();
    assert_eq!(mode & 0o777, 0o640, "mode kept");
    assert_eq!(listing(&dir.path().join("data")), vec!["result.csv"]);
}

#[test]
fn a_fifo_and_a_character_device_are_written_in_place() {
    let dir = tempfile::tempdir().expect("temporary directory");
    let fifo = dir.path().join("pipe");
    nix::unistd::mkfifo(&fifo, nix::sys::stat::Mode::from_bits_truncate(0o600)).expect("mkfifo");
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).expect("read the FIFO"))
    };
    assert_ok(&fairway_in(dir.path(), &["simulate", "--output", "pipe"]));
    let text = reader.join().expect("reader");
    assert_eq!(text.lines().count(), 202);
    let meta = std::fs::symlink_metadata(&fifo).expect("fifo");
    assert!(std::os::unix::fs::FileTypeExt::is_fifo(&meta.file_type()));
    assert_eq!(listing(dir.path()), vec!["pipe"]);

    assert_ok(&fairway_in(
        dir.path(),
        &["simulate", "--output", "/dev/null"],
    ));
    let meta = std::fs::metadata("/dev/null").expect("/dev/null");
    assert!(std::os::unix::fs::FileTypeExt::is_char_device(
        &meta.file_type()
    ));
}

#[test]
fn a_directory_is_refused() {
    let dir = tempfile::tempdir().expect("temporary directory");
    std::fs::create_dir(dir.path().join("out")).expect("mkdir");
    let out = fairway_in(dir.path(), &["simulate", "--output", "out"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("out: is a directory"), "{stderr}");
}

#[test]
fn ctrl_c_removes_the_temporary_file_and_keeps_the_old_result() {
    let dir = tempfile::tempdir().expect("temporary directory");
    std::fs::write(dir.path().join("big.csv"), "good\n").expect("old result");
    // Ten million rows: far longer than the test waits.
    let child = Command::new(env!("CARGO_BIN_EXE_fairway"))
        .args([
            "simulate",
            "--interval",
            "1 ns",
            "--max-output-rows",
            "2e7",
            "--output",
            "big.csv",
        ])
        .current_dir(dir.path())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start fairway");
    // Wait until the temporary file has rows in it.
    let start = Instant::now();
    loop {
        let tmp = listing(dir.path())
            .into_iter()
            .find(|n| n.starts_with(".big.csv.tmp"));
        let size = tmp
            .and_then(|n| std::fs::metadata(dir.path().join(n)).ok())
            .map_or(0, |m| m.len());
        if size > 100_000 {
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no temporary file: {:?}",
            listing(dir.path())
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let pid = Pid::from_raw(child.id() as i32);
    kill(pid, Signal::SIGINT).expect("send SIGINT");
    let out = child.wait_with_output().expect("wait");
    assert_eq!(out.status.code(), Some(130), "{out:?}");
    assert!(String::from_utf8_lossy(&out.stderr).contains("interrupted"));
    assert_eq!(
        listing(dir.path()),
        vec!["big.csv"],
        "temporary file removed"
    );
    assert_eq!(
        std::fs::read_to_string(dir.path().join("big.csv")).expect("old"),
        "good\n"
    );
}
