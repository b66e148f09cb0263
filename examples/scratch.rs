use shading_study::*;
fn main() {
    let scene = Scene::default();
    let mesh = load_mesh(&scene).unwrap();
    let ctx = Context::new().unwrap();
    let r = Renderer::new(&ctx).unwrap();
    let p = r.prepare(&scene, &mesh).unwrap();
    for m in ShadingModel::ALL {
        let c = r.measure(&p, m, 10).unwrap();
        println!("{}", serde_json::to_string(&c).unwrap());
    }
    let f = r.render(&p, ShadingModel::Phong).unwrap();
    println!("covered {}", f.covered_count());
}
