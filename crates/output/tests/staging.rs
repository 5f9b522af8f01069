//! A staging of outputs (`quadcog_output::Staging`): every file
//! written while it is open stays its temporary sibling until the commit
//! renames them all; a staging dropped, or abandoned by a signal, removes
//! them. One test, as the staging is the process's one: the steps run in
//! order.

use std::path::{Path, PathBuf};

use quadcog_output::{Staging, StagingError, abandon_staged, write_file};

fn every_file(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let p = e.path();
        if p.is_dir() { out.extend(every_file(&p)) } else { out.push(p) }
    }
    out.sort();
    out
}

fn write(path: &Path, text: &str) -> std::io::Result<()> {
    write_file(path, |w| w.write_all(text.as_bytes())).map_err(|e| e.source)
}

#[test]
fn a_staging_replaces_all_of_its_outputs_or_none() {
    let dir = std::env::temp_dir().join(format!("quadcog-staging-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let (a, b) = (dir.join("a.txt"), dir.join("sub/b.txt"));

    // Committed: both files, nothing else.
    let staging = Staging::open().unwrap();
    assert!(matches!(Staging::open(), Err(StagingError::Open)), "one staging at a time");
    write(&a, "first a").unwrap();
    write(&b, "draft b").unwrap();
    write(&b, "first b").unwrap();
    assert!(!a.exists() && !b.exists(), "nothing under its name before the commit");
    assert_eq!(staging.commit().unwrap(), 2, "a path written twice is one output");
    assert_eq!(every_file(&dir), [a.clone(), b.clone()]);
    assert_eq!(std::fs::read_to_string(&b).unwrap(), "first b", "the last content");

    // Dropped: nothing replaced, no temporary file, no directory made.
    let staging = Staging::open().unwrap();
    write(&a, "second a").unwrap();
    write(&dir.join("new/c.txt"), "c").unwrap();
    drop(staging);
    assert_eq!(every_file(&dir), [a.clone(), b.clone()]);
    assert!(!dir.join("new").exists(), "the directory made for a dropped file goes");
    assert_eq!(std::fs::read_to_string(&a).unwrap(), "first a");

    // A final path that is a directory is refused when written; one that
    // became a directory after its file was written: the commit replaces
    // nothing.
    std::fs::create_dir_all(dir.join("report.md")).unwrap();
    let err = write(&dir.join("report.md"), "report").unwrap_err();
    assert!(err.to_string().contains("is a directory"), "{err}");
    std::fs::remove_dir(dir.join("report.md")).unwrap();
    let staging = Staging::open().unwrap();
    write(&a, "third a").unwrap();
    write(&dir.join("report.md"), "report").unwrap();
    std::fs::create_dir_all(dir.join("report.md")).unwrap();
    let err = staging.commit().unwrap_err();
    assert!(matches!(&err, StagingError::Directory(p) if p.ends_with("report.md")), "{err}");
    assert_eq!(std::fs::read_to_string(&a).unwrap(), "first a");
    assert_eq!(every_file(&dir), [a.clone(), b.clone()]);
    std::fs::remove_dir(dir.join("report.md")).unwrap();

    // Abandoned while a file is being written (a signal): that file and
    // the finished ones go, and the write in progress ends in an error.
    let staging = Staging::open().unwrap();
    write(&dir.join("done.txt"), "done").unwrap();
    let during = write_file(&dir.join("half.txt"), |w| {
        w.write_all(b"half")?;
        w.flush()?;
        assert_eq!(abandon_staged(), 2, "the finished file and the one being written");
        w.write_all(b" more")
    });
    assert!(during.is_err(), "a file finished after the abandon is not kept");
    assert_eq!(staging.commit().unwrap(), 0);
    assert_eq!(every_file(&dir), [a.clone(), b.clone()]);

    // Without a staging a write lands at once; a signal while it is being
    // written removes its temporary file.
    write(&a, "fourth a").unwrap();
    assert_eq!(std::fs::read_to_string(&a).unwrap(), "fourth a");
    let during = write_file(&dir.join("loose.txt"), |w| {
        w.write_all(b"loose")?;
        assert_eq!(abandon_staged(), 1, "the file being written");
        Ok(())
    });
    assert!(during.is_err());
    assert_eq!(every_file(&dir), [a.clone(), b.clone()]);
    std::fs::remove_dir_all(&dir).unwrap();
}
