use inoise_cli::paper::*;
fn main() {
    let n = inoise::Noise::PERLIN;
    let size = 512;
    for p in Panel::BOTH {
        let img = render(size, |x, y| fig1_pixel(&n, p, x, y, size), &|_| {});
        let buf: Vec<u8> = img.iter().map(|&v| to_u8(v)).collect();
        image::save_buffer(format!("/tmp/figs/fig1{}.png", p.letter()), &buf, size, size, image::ColorType::L8)
            .unwrap();
        let img = render(size, |x, y| fig2_intensity(p, fig2_value(&n, p, x, y)), &|_| {});
        let buf: Vec<u8> = img.iter().map(|&v| to_u8(v)).collect();
        image::save_buffer(format!("/tmp/figs/fig2{}.png", p.letter()), &buf, size, size, image::ColorType::L8)
            .unwrap();
        let t = std::time::Instant::now();
        println!("{:?} {:?} {:?}", p, defects(&n, p, 400_000, 5), t.elapsed());
    }
}
