fn main() {
    let name = std::env::args().nth(1).unwrap_or("hf".into());
    let model = gfins::io::load_model(name.as_ref()).unwrap();
    let cube = gfins::SensorArray::cube(0.25).unwrap();
    let s = gfins::Settings::new(model.record.unwrap());
    let t = std::time::Instant::now();
    for _ in 0..10 {
        std::hint::black_box(gfins::predict(&model, &cube, &s).unwrap());
    }
    eprintln!("{:?}", t.elapsed() / 10);
}
