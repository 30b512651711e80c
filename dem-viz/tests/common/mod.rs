//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// A fresh, empty directory unique to this process and `name`; removed when dropped,
/// except after a failure, so the files can be inspected.
pub struct TestDir(PathBuf);

impl std::ops::Deref for TestDir {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl Drop for TestDir {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

pub fn fresh_dir(name: &str) -> TestDir {
    let dir = std::env::temp_dir().join(format!("dem-viz-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create test dir");
    TestDir(dir)
}

/// Width and height from a PNG's IHDR chunk; panics if the signature or chunk is wrong.
pub fn png_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).expect("read png");
    assert!(b.len() > 33, "{} is too short for a PNG", path.display());
    assert_eq!(
        &b[..8],
        &[137, 80, 78, 71, 13, 10, 26, 10],
        "PNG signature of {}",
        path.display()
    );
    assert_eq!(&b[12..16], b"IHDR", "first chunk of {}", path.display());
    let w = u32::from_be_bytes([b[16], b[17], b[18], b[19]]);
    let h = u32::from_be_bytes([b[20], b[21], b[22], b[23]]);
    (w, h)
}

/// Width and height attributes of the root `<svg>` element.
pub fn svg_size(svg: &str) -> (u32, u32) {
    let head = &svg[..svg.find('>').expect("svg root")];
    (attr(head, "width") as u32, attr(head, "height") as u32)
}

/// Numeric attribute `name="..."` of an element's text.
pub fn attr(elem: &str, name: &str) -> f64 {
    let key = format!(" {name}=\"");
    let start = elem
        .find(&key)
        .unwrap_or_else(|| panic!("no {name} in {elem}"))
        + key.len();
    let end = start + elem[start..].find('"').expect("closing quote");
    elem[start..end]
        .parse()
        .unwrap_or_else(|_| panic!("{name} not numeric in {elem}"))
}

/// String attribute `name="..."` of an element's text.
pub fn attr_str<'a>(elem: &'a str, name: &str) -> &'a str {
    let key = format!(" {name}=\"");
    let start = elem
        .find(&key)
        .unwrap_or_else(|| panic!("no {name} in {elem}"))
        + key.len();
    let end = start + elem[start..].find('"').expect("closing quote");
    &elem[start..end]
}

/// All elements `<tag ...>` of the SVG, as their opening-tag text.
pub fn elements<'a>(svg: &'a str, tag: &str) -> Vec<&'a str> {
    let open = format!("<{tag} ");
    svg.match_indices(&open)
        .map(|(i, _)| &svg[i..i + svg[i..].find('>').expect("tag end")])
        .collect()
}

/// `(x, y)` of the `<text>` element whose content is exactly `content`.
pub fn text_pos(svg: &str, content: &str) -> Option<(f64, f64)> {
    let mut rest = svg;
    while let Some(i) = rest.find("<text ") {
        let tail = &rest[i..];
        let end = tail.find('>')?;
        let close = tail.find("</text>")?;
        if tail[end + 1..close].trim() == content {
            let head = &tail[..end];
            return Some((attr(head, "x"), attr(head, "y")));
        }
        rest = &tail[close..];
    }
    None
}

/// Names of the entries of `dir`, sorted.
pub fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}
