// Scratch: render a material with the reference renderer to a PPM (dev aid).
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let text = std::fs::read_to_string(&args[1]).unwrap();
    let (m, d) = matgraph_graph::compile(&text);
    let m = m.unwrap_or_else(|| panic!("{}", d.render("x", &text)));
    let scene = matgraph_reference::scene::Scene::default();
    let mesh = matgraph_reference::scene::MeshKind::parse(
        args.get(3).map(|s| s.as_str()).unwrap_or("sphere"),
    )
    .unwrap()
    .mesh();
    let setup = matgraph_reference::Setup {
        scene: &scene,
        mesh: &mesh,
        width: 128,
        height: 128,
        values: &[],
        textures: &[],
        emulation: matgraph_graph::eval::Emulation::EXACT,
    };
    let t = std::time::Instant::now();
    let img = matgraph_reference::render(&m, &setup);
    eprintln!("{:?}", t.elapsed());
    let bytes = img.to_srgb8();
    let mut out = format!("P6\n{} {}\n255\n", img.width, img.height).into_bytes();
    for px in bytes.chunks(4) {
        out.extend_from_slice(&px[..3]);
    }
    std::fs::write(&args[2], out).unwrap();
}
