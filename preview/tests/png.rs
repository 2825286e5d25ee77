//! Texture file loading: clear errors, never a panic. No GPU needed.

use matgraph_preview::{RgbaImage, decode_png, encode_png, load_cube, load_png};

#[test]
fn missing_file_is_a_clear_error() {
    let e = load_png(std::path::Path::new("/nonexistent/tex.png"), true).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("/nonexistent/tex.png") && msg.contains("cannot read"),
        "{msg}"
    );
}

#[test]
fn corrupt_png_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.png");
    std::fs::write(&p, b"\x89PNG\r\n\x1a\nthis is not a png").unwrap();
    let msg = load_png(&p, true).unwrap_err().to_string();
    assert!(
        msg.contains("bad.png") && msg.contains("not a readable PNG"),
        "{msg}"
    );
    let text = dir.path().join("text.png");
    std::fs::write(&text, b"hello").unwrap();
    assert!(load_png(&text, true).is_err());
    // Truncated after a valid header.
    let good = encode_png(&RgbaImage::from_pixel(8, 8, image_pixel())).unwrap();
    assert!(decode_png(&good[..good.len() / 2], true).is_err());
}

fn image_pixel() -> image::Rgba<u8> {
    image::Rgba([10, 20, 30, 255])
}

#[test]
fn round_trip_and_mips() {
    let img = RgbaImage::from_pixel(8, 4, image_pixel());
    let t = decode_png(&encode_png(&img).unwrap(), false).unwrap();
    assert_eq!((t.width, t.height, t.levels.len()), (8, 4, 4));
    assert_eq!(t.levels[0][0], [10, 20, 30, 255]);
    assert!(!t.srgb);
}

#[test]
fn cube_faces_must_be_six_square_and_equal() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, w: u32, h: u32| {
        let p = dir.path().join(name);
        std::fs::write(
            &p,
            encode_png(&RgbaImage::from_pixel(w, h, image_pixel())).unwrap(),
        )
        .unwrap();
        p
    };
    let sq: Vec<_> = (0..6).map(|i| write(&format!("f{i}.png"), 4, 4)).collect();
    let c = load_cube(&sq, true).unwrap();
    assert_eq!(c.faces[5].width, 4);
    assert!(
        load_cube(&sq[..5], true)
            .unwrap_err()
            .to_string()
            .contains("six")
    );
    let mut mixed = sq.clone();
    mixed[3] = write("big.png", 8, 8);
    assert!(
        load_cube(&mixed, true)
            .unwrap_err()
            .to_string()
            .contains("same size")
    );
    mixed[3] = write("rect.png", 4, 2);
    assert!(
        load_cube(&mixed, true)
            .unwrap_err()
            .to_string()
            .contains("square")
    );
}

#[test]
fn rows_are_stored_bottom_up() {
    let img = RgbaImage::from_fn(1, 2, |_, y| {
        image::Rgba([if y == 0 { 255 } else { 0 }, 0, 0, 255])
    });
    let t = decode_png(&encode_png(&img).unwrap(), true).unwrap();
    assert_eq!(
        t.levels[0][0],
        [0, 0, 0, 255],
        "row 0 is the picture's bottom row"
    );
    assert_eq!(t.levels[0][1], [255, 0, 0, 255]);
}
