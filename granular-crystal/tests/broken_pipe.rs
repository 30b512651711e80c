//! A reader that leaves early (`granular-crystal … | head -1`) ends the command quietly, as it
//! ends any Unix filter, instead of a panic with a backtrace on the next `println!`.

use std::process::{Command, Stdio};

#[test]
fn a_closed_stdout_ends_the_command_without_a_panic() {
    let bin = env!("CARGO_BIN_EXE_granular-crystal");
    // The shell waits before it starts the binary, so the pipe's reader is gone by the time
    // the first line is printed: the write meets a closed pipe every time.
    let mut child = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "sleep 0.3; exec '{bin}' collision --material steel --speed 0.5"
        ))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start sh");
    drop(child.stdout.take());
    let out = child.wait_with_output().expect("wait");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !stderr.contains("panicked"),
        "a closed stdout made the command panic: {stderr}"
    );
    assert!(
        !out.status.success() || stderr.is_empty(),
        "status {:?}, stderr {stderr}",
        out.status
    );
}
