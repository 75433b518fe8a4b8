//! A sweep split over four processes, as a job array runs it, gives the
//! one-process table byte for byte (the sweep of examples/sweep.rs, over a
//! shorter horizon).

use std::process::{Command, Stdio};

use blf_runtime::sim::{Shard, Sweep};

#[allow(dead_code)]
#[path = "../examples/paper/cases.rs"]
mod cases;
#[path = "../examples/rig/ex1_sweep.rs"]
mod ex1_sweep;

/// The horizon of each run (the example's is 20 s).
const T_END: f64 = 1.0;

/// Where a child process writes its rows.
const CHILD: &str = "BLF_TEST_SHARD_CSV";

/// A task of the array: with `BLF_TEST_SHARD_CSV` set (by the test below,
/// which starts this binary four times), writes its shard's rows there;
/// otherwise nothing.
#[test]
fn shard_task() {
    let Ok(path) = std::env::var(CHILD) else {
        return;
    };
    let shard = Shard::from_env()
        .unwrap()
        .expect("the parent sets the shard");
    let runs = ex1_sweep::run(T_END, |_| Sweep::new().with_shard(shard)).unwrap();
    std::fs::write(path, ex1_sweep::csv(&runs, false)).unwrap();
}

#[test]
fn four_processes_give_the_one_process_table() {
    if std::env::var(CHILD).is_ok() {
        return;
    }
    let exe = std::env::current_exe().unwrap();
    let dir = std::env::temp_dir().join(format!("blf-shards-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let tasks: Vec<_> = (0..4)
        .map(|k| {
            let path = dir.join(format!("shard{k}.csv"));
            let child = Command::new(&exe)
                .args(["--exact", "shard_task", "--test-threads", "1", "--quiet"])
                .env("SLURM_ARRAY_TASK_ID", k.to_string())
                .env("SLURM_ARRAY_TASK_COUNT", "4")
                .env_remove("SLURM_ARRAY_TASK_MIN")
                .env_remove("SLURM_ARRAY_TASK_STEP")
                .env(CHILD, &path)
                .stdout(Stdio::null())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap();
            (child, path)
        })
        .collect();
    let whole = ex1_sweep::csv(&ex1_sweep::run(T_END, |_| Sweep::new()).unwrap(), true);
    let mut lines = Vec::new();
    for (child, path) in tasks {
        let done = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&done.stderr);
        assert!(done.status.success(), "{}: {stderr}", path.display());
        let text = std::fs::read_to_string(&path).unwrap();
        let rows: Vec<String> = text.lines().map(str::to_string).collect();
        // 80 cases (two rigs × 40): 20 a task.
        assert_eq!(rows.len(), 20, "{}", path.display());
        lines.extend(rows);
    }
    std::fs::remove_dir_all(&dir).unwrap();
    // The merge: the rows sorted by rig (in the table's order) and index.
    let key = |line: &String| {
        let mut fields = line.split(',');
        let rig = fields.next().unwrap().to_string();
        let index: usize = fields.next().unwrap().parse().unwrap();
        (rig != "ideal", index)
    };
    lines.sort_by_key(key);
    let header = whole.lines().next().unwrap();
    let merged = format!("{header}\n{}\n", lines.join("\n"));
    assert_eq!(merged, whole);
    // Some runs failed on the rig: their rows carry the error's text.
    assert!(whole.lines().any(|l| l.ends_with('"')));
}
