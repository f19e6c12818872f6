//! Integration tests of the ridechaos file formats.

use std::fs;
use std::path::Path;

use ridechaos_io::{
    format_f64, npy_header, read_csv, read_manifest, read_npy, remove_stale_staging, write_atomic,
    write_npy, xxh64, Cell, CsvWriter, FolderLock, IoError, Manifest, OutputDir, Replace,
};
use serde_json::json;

/// Names of everything directly in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

// ---------------------------------------------------------------- OutputDir

#[test]
fn commit_makes_the_folder_appear_with_its_files() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let dir = OutputDir::create(&out).unwrap();
    dir.write_file("a.csv", b"x\n1\n").unwrap();
    dir.write_file("fig3/b.csv", b"y\n2\n").unwrap();
    assert!(!out.exists(), "nothing visible before commit");
    assert!(dir.path().starts_with(tmp.path()));
    let committed = dir.commit().unwrap();
    assert_eq!(committed, out);
    assert_eq!(fs::read(out.join("a.csv")).unwrap(), b"x\n1\n");
    assert_eq!(fs::read(out.join("fig3/b.csv")).unwrap(), b"y\n2\n");
    assert_eq!(listing(tmp.path()), vec!["run"], "no temporary folder left");
}

#[test]
fn dropping_without_commit_leaves_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    {
        let dir = OutputDir::create(&out).unwrap();
        dir.write_file("a.csv", b"x\n").unwrap();
        assert!(dir.path().is_dir());
    }
    assert!(!out.exists());
    assert!(listing(tmp.path()).is_empty(), "{:?}", listing(tmp.path()));
}

#[test]
fn parent_under_a_regular_file_is_refused_and_named() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("plain.txt");
    fs::write(&file, b"not a folder").unwrap();
    let out = file.join("run");
    let err = OutputDir::create(&out).unwrap_err();
    assert!(matches!(err, IoError::ParentMissing { .. }), "{err:?}");
    assert!(
        err.to_string().contains(&out.display().to_string()),
        "{err}"
    );
    assert_eq!(listing(tmp.path()), vec!["plain.txt"]);
    assert!(OutputDir::open_resumable(&out).is_err());
}

#[test]
fn missing_parent_is_refused_and_named() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("no/such/run");
    let err = OutputDir::create(&out).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains(&out.display().to_string()), "{msg}");
    assert!(listing(tmp.path()).is_empty());
}

#[cfg(target_os = "linux")]
#[test]
fn unwritable_parent_is_refused_and_named() {
    // /proc refuses new folders, even for root.
    let err = OutputDir::create("/proc/ridechaos-out").unwrap_err();
    assert!(err.to_string().contains("/proc"), "{err}");
    assert!(!Path::new("/proc/ridechaos-out").exists());
}

#[test]
fn existing_file_at_final_path_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    fs::write(&out, b"file").unwrap();
    let err = OutputDir::create(&out).unwrap_err();
    assert!(matches!(err, IoError::NotADirectory { .. }), "{err:?}");
    assert!(err.to_string().contains(&out.display().to_string()));
    assert_eq!(listing(tmp.path()), vec!["run"]);
    assert_eq!(fs::read(&out).unwrap(), b"file");
}

/// Makes `out` a committed ridechaos output folder holding `a.csv` = "old\n".
fn previous_output(out: &Path) {
    let dir = OutputDir::create(out).unwrap();
    dir.write_file("a.csv", b"old\n").unwrap();
    dir.write_file("stale.csv", b"old\n").unwrap();
    dir.write_manifest(&mut sample_manifest()).unwrap();
    dir.commit().unwrap();
}

#[test]
fn commit_replaces_an_existing_output_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    previous_output(&out);

    let dir = OutputDir::create(&out).unwrap();
    dir.write_file("a.csv", b"new\n").unwrap();
    // The old folder is untouched until the commit.
    assert_eq!(fs::read(out.join("a.csv")).unwrap(), b"old\n");
    dir.commit().unwrap();

    assert_eq!(listing(&out), vec!["a.csv"], "no lock file, no old files");
    assert_eq!(fs::read(out.join("a.csv")).unwrap(), b"new\n");
    assert_eq!(listing(tmp.path()), vec!["run"], "old folder removed");
}

#[test]
fn failed_run_keeps_the_previous_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    previous_output(&out);
    {
        let dir = OutputDir::create(&out).unwrap();
        dir.write_file("a.csv", b"half").unwrap();
    }
    assert_eq!(fs::read(out.join("a.csv")).unwrap(), b"old\n");
    assert_eq!(listing(tmp.path()), vec!["run"]);
}

#[test]
fn a_folder_of_other_files_is_never_replaced_unless_asked() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("thesis");
    fs::create_dir_all(out.join("sub")).unwrap();
    fs::write(out.join("thesis.txt"), b"years of work").unwrap();
    let err = OutputDir::create(&out).unwrap_err();
    assert!(matches!(err, IoError::NotAnOutputFolder { .. }), "{err:?}");
    assert!(
        err.to_string().contains("not a ridechaos output folder"),
        "{err}"
    );
    assert_eq!(listing(&out), vec!["sub", "thesis.txt"]);
    assert_eq!(
        listing(tmp.path()),
        vec!["thesis"],
        "no staging folder left"
    );

    // A manifest of another program does not make it ours.
    fs::write(out.join("manifest.json"), br#"{"tool": "other"}"#).unwrap();
    assert!(OutputDir::create(&out).is_err());

    // The files may change between create and commit: checked again at commit.
    let empty = tmp.path().join("empty");
    fs::create_dir(&empty).unwrap();
    let dir = OutputDir::create(&empty).unwrap();
    fs::write(empty.join("notes.txt"), b"written meanwhile").unwrap();
    assert!(matches!(
        dir.commit().unwrap_err(),
        IoError::NotAnOutputFolder { .. }
    ));
    assert_eq!(listing(&empty), vec!["notes.txt"]);

    // Asked for: replaced whole.
    let dir = OutputDir::create_with(&out, Replace::Anything).unwrap();
    dir.write_file("a.csv", b"new\n").unwrap();
    dir.commit().unwrap();
    assert_eq!(listing(&out), vec!["a.csv"]);
}

#[test]
fn an_empty_folder_is_replaced() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    fs::create_dir(&out).unwrap();
    let dir = OutputDir::create(&out).unwrap();
    dir.write_file("a.csv", b"new\n").unwrap();
    dir.commit().unwrap();
    assert_eq!(listing(&out), vec!["a.csv"]);
}

#[test]
fn staging_folders_of_ended_runs_are_removed_and_live_ones_kept() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    // A run that ended without cleaning up: its lock file is there but nobody holds it.
    let dead = tmp.path().join(".run.partial-999999-0");
    fs::create_dir(&dead).unwrap();
    drop(FolderLock::acquire(&dead).unwrap());
    fs::write(dead.join("a.csv"), b"half").unwrap();
    // A run still writing.
    let live = OutputDir::create(&out).unwrap();
    // Another output's staging folder and a user's hidden folder are not touched.
    let other = tmp.path().join(".other.partial-999999-0");
    fs::create_dir(&other).unwrap();
    drop(FolderLock::acquire(&other).unwrap());

    let removed = remove_stale_staging(&out).unwrap();
    assert_eq!(removed, vec![dead.clone()]);
    assert!(!dead.exists());
    assert!(live.path().is_dir());
    assert!(other.is_dir());
}

#[test]
fn relative_final_path_works() {
    // A bare name lives in the current folder; use a unique one and clean up.
    let name = format!("ridechaos-io-test-{}", std::process::id());
    let dir = OutputDir::create(&name).unwrap();
    dir.write_file("a.txt", b"1").unwrap();
    let out = dir.commit().unwrap();
    assert!(Path::new(&name).join("a.txt").is_file());
    fs::remove_dir_all(out).unwrap();
}

#[test]
fn file_names_may_not_leave_the_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = OutputDir::create(tmp.path().join("run")).unwrap();
    assert!(matches!(
        dir.write_file("../escape.txt", b"x"),
        Err(IoError::InvalidName { .. })
    ));
    assert!(dir.write_file("/tmp/escape.txt", b"x").is_err());
    assert!(!tmp.path().join("escape.txt").exists());
}

#[test]
fn resumable_folder_keeps_finished_work() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sweep");
    {
        let dir = OutputDir::open_resumable(&out).unwrap();
        assert!(dir.is_resumable());
        assert_eq!(dir.path(), out);
        let mut w =
            CsvWriter::append(dir.file_path("points.csv").unwrap(), &["param", "r"]).unwrap();
        w.write_numbers(&[0.1, 1.0]).unwrap();
        // Simulated kill: the writer and folder are dropped without any final step.
    }
    let dir = OutputDir::open_resumable(&out).unwrap();
    let table = read_csv(dir.file_path("points.csv").unwrap()).unwrap();
    assert_eq!(table.column_f64("param").unwrap(), vec![0.1]);
    dir.write_file("summary.json", b"{}\n").unwrap();
    assert_eq!(dir.commit().unwrap(), out);
    assert_eq!(listing(&out), vec!["points.csv", "summary.json"]);
}

#[test]
fn write_atomic_replaces_and_leaves_no_temporary() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("final.csv");
    write_atomic(&path, b"one\n").unwrap();
    write_atomic(&path, b"two\n").unwrap();
    assert_eq!(fs::read(&path).unwrap(), b"two\n");
    assert_eq!(listing(tmp.path()), vec!["final.csv"]);
    let err = write_atomic(tmp.path().join("missing/x.csv"), b"x").unwrap_err();
    assert!(err.to_string().contains("x.csv"), "{err}");
}

// ---------------------------------------------------------------- CSV

fn tricky_numbers() -> Vec<f64> {
    vec![
        -0.0,
        0.0,
        1e-300,
        0.1 + 0.2,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::MAX,
        f64::MIN_POSITIVE,
        5e-324,
        -123456.789,
        1e16,
        std::f64::consts::PI,
    ]
}

fn same_bits(a: f64, b: f64) -> bool {
    (a.is_nan() && b.is_nan()) || a.to_bits() == b.to_bits()
}

#[test]
fn csv_round_trips_tricky_values() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("t.csv");
    let texts = [
        "plain",
        "with,comma",
        "with \"quotes\"",
        "",
        "two\nlines",
        " padded ",
    ];
    let numbers = tricky_numbers();
    let mut w = CsvWriter::create(&path, &["x", "label", "odd,name"]).unwrap();
    for (i, &x) in numbers.iter().enumerate() {
        let label = texts[i % texts.len()];
        w.write_row(&[Cell::Num(x), Cell::Text(label), Cell::Num(i as f64)])
            .unwrap();
    }
    w.finish().unwrap();

    let table = read_csv(&path).unwrap();
    assert_eq!(table.header, vec!["x", "label", "odd,name"]);
    let xs = table.column_f64("x").unwrap();
    assert_eq!(xs.len(), numbers.len());
    for (a, b) in xs.iter().zip(&numbers) {
        assert!(same_bits(*a, *b), "{a} vs {b}");
    }
    assert!(xs[0].is_sign_negative(), "-0.0 keeps its sign");
    let labels = table.column_text("label").unwrap();
    for (i, label) in labels.iter().enumerate() {
        assert_eq!(*label, texts[i % texts.len()]);
    }
    let text = fs::read_to_string(&path).unwrap();
    assert!(text.starts_with("x,label,\"odd,name\"\n-0,plain,0\n0,\"with,comma\",1\n"));
    assert!(text.contains("\n1e-300,\"with \"\"quotes\"\"\",2\n"));
    assert!(text.contains("\n0.30000000000000004,,3\n"));
    assert!(text.contains("\nnan,\"two\nlines\",4\ninf, padded ,5\n-inf,plain,6\n"));
}

#[test]
fn csv_bytes_are_deterministic() {
    let tmp = tempfile::tempdir().unwrap();
    let write = |name: &str| {
        let path = tmp.path().join(name);
        let mut w = CsvWriter::create(&path, &["a", "b"]).unwrap();
        for i in 0..1000 {
            let x = i as f64 * 0.001;
            w.write_numbers(&[x, x.sin()]).unwrap();
        }
        w.finish().unwrap();
        fs::read(path).unwrap()
    };
    let first = write("1.csv");
    assert_eq!(first, write("2.csv"));
    assert_eq!(xxh64(&first), xxh64(&write("3.csv")));
}

#[test]
fn csv_append_survives_a_reopen() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("sweep.csv");
    {
        let mut w = CsvWriter::append(&path, &["param", "value"]).unwrap();
        w.write_numbers(&[1.0, 10.0]).unwrap();
        // Flushed after the call: readable while the writer is still open.
        assert_eq!(read_csv(&path).unwrap().rows.len(), 1);
    }
    {
        let mut w = CsvWriter::append(&path, &["param", "value"]).unwrap();
        let rows = [
            [Cell::Num(2.0), Cell::Num(20.0)],
            [Cell::Num(3.0), Cell::Num(30.0)],
        ];
        w.write_rows(rows).unwrap();
    }
    let t = read_csv(&path).unwrap();
    assert_eq!(t.column_f64("param").unwrap(), vec![1.0, 2.0, 3.0]);
    assert_eq!(
        fs::read_to_string(&path).unwrap(),
        "param,value\n1,10\n2,20\n3,30\n"
    );
}

#[test]
fn csv_append_cuts_a_torn_last_line() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("sweep.csv");
    fs::write(&path, "param,value\n1,10\n2,2").unwrap();
    let mut w = CsvWriter::append(&path, &["param", "value"]).unwrap();
    w.write_numbers(&[2.0, 20.0]).unwrap();
    drop(w);
    assert_eq!(
        fs::read_to_string(&path).unwrap(),
        "param,value\n1,10\n2,20\n"
    );
}

#[test]
fn csv_append_refuses_another_header() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("sweep.csv");
    fs::write(&path, "a,b\n1,2\n").unwrap();
    let err = CsvWriter::append(&path, &["a", "c"]).unwrap_err();
    assert!(matches!(err, IoError::HeaderMismatch { .. }), "{err:?}");
    assert!(err.to_string().contains("sweep.csv"));
    assert_eq!(fs::read_to_string(&path).unwrap(), "a,b\n1,2\n");
}

#[test]
fn csv_errors_name_file_line_and_column() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("bad.csv");
    fs::write(&path, "t,z_s\n0,1\n0.5,abc\n").unwrap();
    let t = read_csv(&path).unwrap();
    let err = t.column_f64("z_s").unwrap_err();
    match &err {
        IoError::Parse { line, column, .. } => assert_eq!((*line, *column), (3, 2)),
        other => panic!("{other:?}"),
    }
    let msg = err.to_string();
    assert!(msg.contains("bad.csv:3: column 2"), "{msg}");
    assert!(msg.contains("z_s") && msg.contains("abc"), "{msg}");

    let err = t.column("phi").unwrap_err();
    assert!(err.to_string().contains("phi") && err.to_string().contains("bad.csv"));
}

#[test]
fn csv_rows_of_numbers_are_their_format_f64_joined() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("n.csv");
    let numbers = tricky_numbers();
    let header: Vec<String> = (0..numbers.len()).map(|i| format!("c{i}")).collect();
    let mut w = CsvWriter::create(&path, &header).unwrap();
    w.write_numbers(&numbers).unwrap();
    w.finish().unwrap();
    let cells: Vec<String> = numbers.iter().map(|&x| format_f64(x)).collect();
    let expected = format!("{}\n{}\n", header.join(","), cells.join(","));
    assert_eq!(fs::read_to_string(&path).unwrap(), expected);
    assert!(expected.contains("\n-0,0,1e-300,0.30000000000000004,nan,inf,-inf,"));
}

#[test]
fn csv_row_width_is_checked() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("w.csv");
    let mut w = CsvWriter::create(&path, &["a", "b"]).unwrap();
    assert!(matches!(
        w.write_numbers(&[1.0]),
        Err(IoError::RowWidth {
            expected: 2,
            found: 1,
            ..
        })
    ));
    let rows = [vec![Cell::Num(1.0), Cell::Num(2.0)], vec![Cell::Num(3.0)]];
    assert!(w.write_rows(&rows).is_err());
    w.finish().unwrap();
    assert_eq!(
        fs::read_to_string(&path).unwrap(),
        "a,b\n",
        "no partial batch"
    );
}

// ---------------------------------------------------------------- NPY

#[test]
fn npy_round_trips() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("a.npy");
    let data: Vec<f64> = tricky_numbers().into_iter().take(12).collect();
    write_npy(&path, 4, 3, &data).unwrap();
    let a = read_npy(&path).unwrap();
    assert_eq!((a.rows, a.cols), (4, 3));
    for (x, y) in a.data.iter().zip(&data) {
        assert!(same_bits(*x, *y));
    }
    assert!(same_bits(a.get(1, 0), data[3]));

    write_npy(&path, 0, 5, &[]).unwrap();
    let empty = read_npy(&path).unwrap();
    assert_eq!((empty.rows, empty.cols, empty.data.len()), (0, 5, 0));
}

#[test]
fn npy_header_matches_numpy_for_3_by_2() {
    // numpy 2.x: np.save(f, np.zeros((3, 2))) writes exactly this header.
    let mut expected = b"\x93NUMPY\x01\x00\x76\x00".to_vec();
    expected.extend_from_slice(b"{'descr': '<f8', 'fortran_order': False, 'shape': (3, 2), }");
    expected.extend_from_slice(&[b' '; 58]);
    expected.push(b'\n');
    assert_eq!(expected.len(), 128);

    let header = npy_header(3, 2);
    assert_eq!(header.len() % 64, 0);
    assert_eq!(header, expected);

    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("a.npy");
    let data = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
    write_npy(&path, 3, 2, &data).unwrap();
    let bytes = fs::read(&path).unwrap();
    assert_eq!(&bytes[..128], &expected[..]);
    assert_eq!(bytes.len(), 128 + 6 * 8);
    assert_eq!(&bytes[128..136], &1.0f64.to_le_bytes());
}

#[test]
fn npy_shape_mismatch_is_an_error() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("a.npy");
    let err = write_npy(&path, 2, 2, &[1.0]).unwrap_err();
    assert!(matches!(err, IoError::ShapeMismatch { .. }));
    assert!(!path.exists());
    fs::write(&path, b"garbage").unwrap();
    let err = read_npy(&path).unwrap_err();
    assert!(err.to_string().contains("a.npy"), "{err}");
}

// ---------------------------------------------------------------- Manifest

fn sample_manifest() -> Manifest {
    // Keys deliberately out of order.
    let params = json!({"m_s": 1500.0, "amp": 0.05, "k_sf": {"z": 1, "a": 2}});
    Manifest::new(
        "ridechaos",
        "0.1.0",
        vec![
            "ridechaos".into(),
            "simulate".into(),
            "--out".into(),
            "run".into(),
        ],
        params,
        vec!["b".into(), "a".into(), "c".into(), "d".into()],
        json!({"steps_per_period": 200, "method": "rk4"}),
    )
}

#[test]
fn manifest_is_deterministic_and_hashes_files() {
    let tmp = tempfile::tempdir().unwrap();
    let mut outputs = Vec::new();
    for (i, run) in ["one", "two"].iter().enumerate() {
        let dir = OutputDir::create(tmp.path().join(run)).unwrap();
        dir.write_file("timeseries.csv", b"t,z_s\n0,0\n").unwrap();
        write_npy(dir.file_path("state.npy").unwrap(), 1, 2, &[1.0, 2.0]).unwrap();
        let mut m = sample_manifest().with_git_hash("abc123");
        m.seed = Some(7);
        m.timing.elapsed_s = 1.0 + i as f64;
        dir.write_manifest(&mut m).unwrap();
        let out = dir.commit().unwrap();
        outputs.push((m, fs::read(out.join("manifest.json")).unwrap()));
    }
    let (m1, bytes1) = &outputs[0];
    let (m2, bytes2) = &outputs[1];
    assert_ne!(bytes1, bytes2, "timing differs");
    assert_eq!(
        m1.to_comparable_json_bytes().unwrap(),
        m2.to_comparable_json_bytes().unwrap()
    );
    let mut m2_same_time = m2.clone();
    m2_same_time.timing = m1.timing.clone();
    assert_eq!(&m2_same_time.to_json_bytes().unwrap(), bytes1);

    let text = String::from_utf8(bytes1.clone()).unwrap();
    // Nested keys are sorted; struct fields keep their order.
    let amp = text.find("\"amp\"").unwrap();
    let k_sf = text.find("\"k_sf\"").unwrap();
    let m_s = text.find("\"m_s\"").unwrap();
    assert!(amp < k_sf && k_sf < m_s, "{text}");
    assert!(text.find("\"method\"").unwrap() < text.find("\"steps_per_period\"").unwrap());
    assert!(text.find("\"tool\"").unwrap() < text.find("\"files\"").unwrap());
    assert!(text.contains("\"git_hash\": \"abc123\""));
    assert!(text.ends_with("}\n"));

    assert_eq!(m1.files.len(), 2);
    assert_eq!(m1.files[0].name, "state.npy");
    assert_eq!(m1.files[1].name, "timeseries.csv");
    assert_eq!(m1.files[1].size_bytes, 10);
    assert_eq!(
        m1.files[1].xxh64,
        format!("{:016x}", xxh64(b"t,z_s\n0,0\n"))
    );
    let npy = fs::read(tmp.path().join("one/state.npy")).unwrap();
    assert_eq!(m1.files[0].xxh64, format!("{:016x}", xxh64(&npy)));

    let back = read_manifest(tmp.path().join("one/manifest.json")).unwrap();
    assert_eq!(&back, m1);
    // The hash `xxhsum` prints for the file, independently computed (Python's `xxhash`).
    assert_eq!(m1.files[1].xxh64, "6755d66308f48033");
    assert!(!text.contains("fnv1a64"), "{text}");

    // A manifest of an earlier version, with FNV-1a hashes, still reads (a shard to merge).
    let old = text.replace("\"xxh64\"", "\"fnv1a64\"");
    let old_path = tmp.path().join("old-manifest.json");
    fs::write(&old_path, old).unwrap();
    let back = read_manifest(&old_path).unwrap();
    assert_eq!(back.files[1].xxh64, "");
    assert_eq!(
        back.files[1].fnv1a64.as_deref(),
        Some(m1.files[1].xxh64.as_str())
    );
}

#[test]
fn manifest_without_optional_fields_omits_them() {
    let m = sample_manifest();
    let text = String::from_utf8(m.to_json_bytes().unwrap()).unwrap();
    assert!(!text.contains("git_hash"));
    assert!(!text.contains("seed"));
    assert!(!text.contains("extra"));
    assert!(text.contains("\"elapsed_s\": 0.0"));
}

#[test]
fn manifest_read_error_names_the_file() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("manifest.json");
    fs::write(&path, b"{\"tool\": 1}").unwrap();
    let err = read_manifest(&path).unwrap_err();
    assert!(err.to_string().contains("manifest.json"), "{err}");
}

#[test]
fn streamed_npy_is_byte_identical_to_the_whole_array() {
    let tmp = tempfile::tempdir().unwrap();
    // Row counts whose digit counts differ, so that the header is rewritten with another
    // length of digits than it started with.
    for rows in [0usize, 1, 9, 10, 12345] {
        let data: Vec<f64> = (0..rows * 3).map(|i| i as f64 * 0.25 - 7.0).collect();
        let path = tmp.path().join(format!("s{rows}.npy"));
        let mut w = ridechaos_io::NpyWriter::create(&path, 3).unwrap();
        for row in data.chunks(3) {
            w.write_row(row).unwrap();
        }
        assert_eq!(w.rows(), rows);
        w.finish().unwrap();
        assert_eq!(
            fs::read(&path).unwrap(),
            ridechaos_io::npy_bytes(rows, 3, &data)
        );
    }
    let mut w = ridechaos_io::NpyWriter::create(tmp.path().join("bad.npy"), 3).unwrap();
    assert!(matches!(
        w.write_row(&[1.0]),
        Err(IoError::ShapeMismatch { .. })
    ));
}
