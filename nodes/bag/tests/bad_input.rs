//! Bad input to the reader, `info` and `recover`: a typed error with a clear message.

mod common;

use std::fs;
use std::path::Path;
use vsr_bag::*;
use vsr_msgs::Gait;

fn good_bag(dir: &Path) {
    let w = BagWriter::create(dir, BagWriterOptions::default()).expect("create");
    let ch = w
        .add_topic_for::<Gait>("/vsr/gait", &[QosProfile::default()])
        .expect("topic");
    for i in 0..50u64 {
        w.write(ch, &common::gait(5, i), 1_000 + i, 1_000 + i)
            .expect("write");
    }
    w.close().expect("close");
}

fn all_fail(path: &Path) -> Vec<BagError> {
    vec![
        BagReader::open(path).expect_err("open must fail"),
        info(path).expect_err("info must fail"),
    ]
}

#[test]
fn missing_path() {
    let p = Path::new("/nonexistent/vsr/bag");
    for e in all_fail(p) {
        assert!(matches!(e, BagError::NotFound(_)), "{e:?}");
        assert!(
            e.to_string().contains("/nonexistent/vsr/bag")
                && e.to_string().contains("no such file"),
            "{e}"
        );
    }
    assert!(matches!(recover(p), Err(BagError::NotFound(_))));
}

#[test]
fn non_mcap_files() {
    let tmp = tempfile::tempdir().expect("tmp");
    let text = tmp.path().join("notes.mcap");
    fs::write(&text, "this is not an MCAP file\n").expect("write");
    for e in all_fail(&text) {
        assert!(matches!(e, BagError::NotMcap { .. }), "{e:?}");
        assert!(e.to_string().contains("not an MCAP file"), "{e}");
    }
    let empty = tmp.path().join("empty.mcap");
    fs::write(&empty, b"").expect("write");
    for e in all_fail(&empty) {
        assert!(e.to_string().contains("empty file"), "{e}");
    }
    // a bag directory whose storage file is garbage
    let dir = tmp.path().join("bag");
    good_bag(&dir);
    fs::write(dir.join("bag_0.mcap"), vec![0u8; 4096]).expect("clobber");
    for e in all_fail(&dir) {
        assert!(matches!(e, BagError::NotMcap { .. }), "{e:?}");
    }
    assert!(matches!(recover(&dir), Err(BagError::NotMcap { .. })));
}

#[test]
fn truncated_file_is_reported_then_recovered() {
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("bag");
    good_bag(&dir);
    let mcap = dir.join("bag_0.mcap");
    let bytes = fs::read(&mcap).expect("read");
    // cut inside the summary: the data section is intact, footer and magic are gone
    fs::write(&mcap, &bytes[..bytes.len() - 40]).expect("truncate");
    for e in all_fail(&dir) {
        assert!(matches!(e, BagError::Truncated { .. }), "{e:?}");
        assert!(e.to_string().contains("vsr bag recover"), "{e}");
    }
    let report = recover(&dir).expect("recover");
    assert_eq!(report.messages(), 50);
    assert_eq!(info(&dir).expect("info").message_count, 50);
    // cut in the middle of the only chunk: nothing is kept, but the result is a valid bag
    let dir2 = tmp.path().join("bag2");
    good_bag(&dir2);
    let mcap2 = dir2.join("bag2_0.mcap");
    let bytes = fs::read(&mcap2).expect("read");
    fs::write(&mcap2, &bytes[..bytes.len() / 3]).expect("truncate");
    let report = recover(&dir2).expect("recover");
    assert_eq!(report.messages(), 0);
    assert_eq!(info(&dir2).expect("info").message_count, 0);
}

#[test]
fn missing_or_bad_metadata() {
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("bag");
    good_bag(&dir);
    fs::remove_file(dir.join("metadata.yaml")).expect("rm");
    for e in all_fail(&dir) {
        assert!(matches!(e, BagError::MissingMetadata(_)), "{e:?}");
        assert!(e.to_string().contains("metadata.yaml"), "{e}");
    }
    // the .mcap itself is fine, and recover only rewrites metadata.yaml
    assert_eq!(
        info(dir.join("bag_0.mcap")).expect("info").message_count,
        50
    );
    let r = recover(&dir).expect("recover");
    assert!(r.metadata_written && r.files[0].was_complete && r.files[0].backup.is_none());
    assert_eq!(info(&dir).expect("info").count("/vsr/gait"), Some(50));

    fs::write(
        dir.join("metadata.yaml"),
        "rosbag2_bagfile_information: [1, 2",
    )
    .expect("write");
    for e in all_fail(&dir) {
        assert!(matches!(e, BagError::BadMetadata { .. }), "{e:?}");
    }
    // recover replaces an unreadable metadata.yaml
    let r = recover(&dir).expect("recover");
    assert!(r.metadata_written && r.files[0].was_complete);
    assert_eq!(info(&dir).expect("info").count("/vsr/gait"), Some(50));
    let text = "rosbag2_bagfile_information:\n  version: 9\n  storage_identifier: mcap\n  duration: {nanoseconds: 0}\n  starting_time: {nanoseconds_since_epoch: 0}\n  message_count: 0\n  topics_with_message_count: []\n  relative_file_paths: [gone.mcap]\n";
    fs::write(dir.join("metadata.yaml"), text).expect("write");
    for e in all_fail(&dir) {
        assert!(matches!(e, BagError::BadMetadata { .. }), "{e:?}");
        assert!(e.to_string().contains("gone.mcap"), "{e}");
    }
}

#[test]
fn not_ros2_profile_and_empty_dirs() {
    let tmp = tempfile::tempdir().expect("tmp");
    let f = tmp.path().join("plain.mcap");
    {
        let file = std::io::BufWriter::new(fs::File::create(&f).expect("create"));
        let mut w = mcap::WriteOptions::new()
            .profile("")
            .create(file)
            .expect("mcap");
        w.finish().expect("finish");
    }
    for e in all_fail(&f) {
        assert!(matches!(e, BagError::NotRos2 { .. }), "{e:?}");
    }
    let empty = tmp.path().join("empty_dir");
    fs::create_dir(&empty).expect("mkdir");
    assert!(matches!(recover(&empty), Err(BagError::NoStorageFile(_))));
    assert!(matches!(
        BagReader::open(&empty),
        Err(BagError::MissingMetadata(_))
    ));
}
