//! The teaching demo: a small soilbag compressed live in a window. Set the confining
//! pressure, the bag's tensile strength and whether there is a bag; start, pause or step
//! the loading; watch the force chains, the bag's tension and the sigma1-strain curve
//! climb towards the theory line until the bag bursts.
//!
//! `cargo run --release --example teaching_demo --features viewer`
//!
//! Keys: Space run/pause, S step, R rebuild, B bag on/off, Up/Down confining pressure,
//! Left/Right bag strength, +/- speed.
//!
//! Headless checks: `--screenshot FILE.png --frames N` runs N frames with the loading on
//! (after the specimen is built), saves the window as PNG and exits (needs a display, e.g.
//! Xvfb); `--offscreen FILE.png --frames N` runs the same simulation without any window and
//! draws the demo's two panels with the library's renderer, as PNG and as SVG beside it (the
//! window's screenshot is the window's pixels: PNG only).
//!
//! The demo runs the Rapier engine, as every command does; `--engine reference` runs the
//! hand-written one: the same bits, about 3 times faster, for a livelier window.

use std::path::PathBuf;
use std::thread::JoinHandle;

use macroquad::prelude::*;

use clap::Parser;
use soilbag::lab::compression::consolidate;
use soilbag::lab::soilbag::{build_soilbag, SoilbagConfig};
use soilbag::lab::theory;
use soilbag::model::{BoxWalls, WallControl};
use soilbag::plot::LinePlot;
use soilbag::render::{self, Anchor, Prim, Scene, Style, View};
use soilbag::{vec2, Engine, EngineKind};

const FONT_BYTES: &[u8] = include_bytes!(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/DejaVuSans.ttf"));
const WIN: (f32, f32) = (1200.0, 760.0);
/// The specimen's panel (left, top, width, height); the curve goes under it.
const SCENE: (f32, f32, f32, f32) = (10.0, 10.0, 780.0, 470.0);
const CURVE: (f32, f32, f32, f32) = (10.0, 490.0, 780.0, 260.0);
/// Tick labels of the window's curve (px): readable from the back of a lecture room.
const TICK_PX: u16 = 17;

/// What the user can set.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Params {
    confining_kpa: f64,
    strength: f64,
    bag: bool,
    steps_per_frame: u64,
    engine: EngineKind,
}

/// The demo's soilbag: the quick preset made smaller still, so that it runs live.
fn config(p: &Params) -> SoilbagConfig {
    let mut c = SoilbagConfig::quick(p.engine);
    c.bag_b = 0.07;
    c.bag_h = 0.035;
    c.with_bag = p.bag;
    c.bond.tensile_strength = p.strength;
    c
}

/// A built specimen under load.
struct Sim {
    engine: Box<dyn Engine>,
    cfg: SoilbagConfig,
    walls: BoxWalls,
    h0: f64,
    mean_diameter: f64,
    curve: Vec<(f64, f64)>,
    first_break: Option<(f64, f64)>,
    view: View,
    sigma: (f64, f64),
}

impl Sim {
    /// Builds and consolidates the specimen (seconds of work: run it off the UI thread).
    fn build(p: Params) -> soilbag::Result<Sim> {
        let cfg = config(&p);
        let sigma2 = p.confining_kpa * 1e3;
        let built = build_soilbag(&cfg, sigma2)?;
        let mut engine = cfg.engine.build(&built.model)?;
        let mean_diameter = built.mean_diameter;
        let servos = built.walls.all().map(|w| (w, cfg.servo(sigma2, mean_diameter)));
        consolidate(engine.as_mut(), &cfg.loading, sigma2, &servos, &mut |_, _| Ok(()))?;
        let walls = built.walls;
        let h0 = engine.world().wall_span(walls.left);
        let extent = Scene::from_world(engine.world(), "").extent();
        let view = extent.map(|e| e.padded(0.3, 0.1)).unwrap_or(View { lo: vec2(0.0, 0.0), hi: vec2(1.0, 1.0) });
        let mut sim = Sim {
            engine,
            cfg,
            walls,
            h0,
            mean_diameter,
            curve: Vec::new(),
            first_break: None,
            view,
            sigma: (0.0, 0.0),
        };
        sim.sigma = sim.stresses();
        sim.curve.push((0.0, sim.sigma.0));
        Ok(sim)
    }

    fn stresses(&self) -> (f64, f64) {
        let w = self.engine.world();
        (
            0.5 * (w.wall_stress(self.walls.top) + w.wall_stress(self.walls.bottom)) / 1e3,
            0.5 * (w.wall_stress(self.walls.left) + w.wall_stress(self.walls.right)) / 1e3,
        )
    }

    fn strain(&self) -> f64 {
        (self.h0 - self.engine.world().wall_span(self.walls.left)) / self.h0
    }

    /// Compresses for `steps` steps at the preset's strain rate, the sides held at `p`'s
    /// pressure, and records one point of the curve (stresses averaged over the steps).
    fn load(&mut self, p: &Params, steps: u64) -> soilbag::Result<()> {
        let v = 0.5 * self.cfg.loading.strain_rate * self.h0;
        let sigma2 = p.confining_kpa * 1e3;
        // A new target only when the slider moved: setting a servo starts its integral anew.
        let servo = self.cfg.servo(sigma2, self.mean_diameter);
        for w in [self.walls.left, self.walls.right] {
            let same =
                matches!(self.engine.world().walls[w].control, WallControl::Servo(s) if s.target_stress == sigma2);
            if !same {
                self.engine.world_mut().set_wall_control(w, servo);
            }
        }
        let world = self.engine.world_mut();
        world.set_wall_control(self.walls.top, WallControl::Velocity(vec2(0.0, -v)));
        world.set_wall_control(self.walls.bottom, WallControl::Velocity(vec2(0.0, v)));
        for b in world.bonds.params.iter_mut() {
            b.tensile_strength = p.strength;
        }
        let (mut s1, mut s2) = (0.0, 0.0);
        for _ in 0..steps {
            self.engine.step()?;
            let (a, b) = self.stresses();
            s1 += a;
            s2 += b;
        }
        self.sigma = (s1 / steps as f64, s2 / steps as f64);
        let e = self.strain();
        self.curve.push((e, self.sigma.0));
        if self.first_break.is_none() && !self.engine.world().bonds.breaks.is_empty() {
            self.first_break = Some((e, self.sigma.0));
        }
        // The view stays put while the specimen fits, and grows when it does not.
        if let Some(x) = Scene::from_world(self.engine.world(), "").extent() {
            if !self.view.contains(&x) {
                self.view = self.view.union(&x.padded(0.05, 0.05));
            }
        }
        Ok(())
    }

    fn scene(&self) -> Scene {
        let w = self.engine.world();
        let mut s = Scene::from_world(w, if self.cfg.with_bag { "soilbag, live" } else { "soil without a bag, live" });
        s.caption.strain = Some(self.strain());
        s.caption.sigma1_kpa = Some(self.sigma.0);
        s.caption.sigma2_kpa = Some(self.sigma.1);
        s
    }

    /// The theory's sigma1 at failure (kPa) at the set pressure and strength.
    fn theory_kpa(&self, p: &Params) -> f64 {
        let t = if self.cfg.with_bag { p.strength } else { 0.0 };
        theory::sigma1_at_failure(self.cfg.phi_deg, p.confining_kpa * 1e3, t, self.cfg.bag_b, self.cfg.bag_h) / 1e3
    }
}

enum State {
    Building(JoinHandle<soilbag::Result<Sim>>, Params),
    Ready(Box<Sim>),
    Failed(String),
}

struct Demo {
    params: Params,
    state: State,
    running: bool,
    frames_loaded: u64,
}

impl Demo {
    fn new(params: Params) -> Demo {
        let mut d = Demo { params, state: State::Failed(String::new()), running: false, frames_loaded: 0 };
        d.rebuild();
        d
    }

    fn rebuild(&mut self) {
        let p = self.params;
        self.state = State::Building(std::thread::spawn(move || Sim::build(p)), p);
        self.frames_loaded = 0;
    }

    /// Takes up a finished build; loads one frame's worth if running (or `step`).
    fn tick(&mut self, step: bool) {
        if let State::Building(h, _) = &self.state {
            if h.is_finished() {
                let State::Building(h, _) = std::mem::replace(&mut self.state, State::Failed(String::new())) else {
                    unreachable!()
                };
                self.state = match h.join() {
                    Ok(Ok(sim)) => State::Ready(Box::new(sim)),
                    Ok(Err(e)) => State::Failed(e.to_string()),
                    Err(_) => State::Failed("the build panicked".into()),
                };
            }
        }
        if let State::Ready(sim) = &mut self.state {
            if self.running || step {
                if let Err(e) = sim.load(&self.params, self.params.steps_per_frame) {
                    self.state = State::Failed(e.to_string());
                    return;
                }
                self.frames_loaded += 1;
            }
        }
    }

    fn ready(&self) -> Option<&Sim> {
        match &self.state {
            State::Ready(s) => Some(s),
            _ => None,
        }
    }
}

fn colour(c: [u8; 3], a: f32) -> Color {
    Color::from_rgba(c[0], c[1], c[2], (a * 255.0) as u8)
}

/// Draws the library's primitives in the window, shifted by `(ox, oy)`.
fn draw_prims(prims: &[Prim], ox: f32, oy: f32, font: Option<&Font>) {
    for p in prims {
        match p {
            Prim::Rect { x, y, w, h, fill } => draw_rectangle(ox + x, oy + y, *w, *h, colour(*fill, 1.0)),
            Prim::Disk { x, y, r, fill } => draw_circle(ox + x, oy + y, *r, colour(*fill, 1.0)),
            Prim::Ring { x, y, r, width, colour: c } => draw_circle_lines(ox + x, oy + y, *r, *width, colour(*c, 1.0)),
            Prim::Line { a, b, width, colour: c, alpha } => {
                draw_line(ox + a.0, oy + a.1, ox + b.0, oy + b.1, *width, colour(*c, *alpha))
            }
            Prim::Text { x, y, size, anchor, vertical, colour: c, text } => {
                let fs = size.round().max(6.0) as u16;
                let w = measure_text(text, font, fs, 1.0).width;
                let shift = match anchor {
                    Anchor::Start => 0.0,
                    Anchor::Middle => -0.5 * w,
                    Anchor::End => -w,
                };
                let params = TextParams {
                    font,
                    font_size: fs,
                    color: colour(*c, 1.0),
                    rotation: if *vertical { -std::f32::consts::FRAC_PI_2 } else { 0.0 },
                    ..Default::default()
                };
                if *vertical {
                    draw_text_ex(text, ox + x + 0.35 * size, oy + y - shift, params);
                } else {
                    draw_text_ex(text, ox + x + shift, oy + y, params);
                }
            }
        }
    }
}

fn text(s: &str, x: f32, y: f32, size: u16, font: Option<&Font>, c: Color) {
    draw_text_ex(s, x, y, TextParams { font, font_size: size, color: c, ..Default::default() });
}

/// A button; true when clicked.
fn button(label: &str, x: f32, y: f32, w: f32, font: Option<&Font>, on: bool) -> bool {
    let h = 30.0;
    let (mx, my) = mouse_position();
    let hover = mx >= x && mx <= x + w && my >= y && my <= y + h;
    let fill = if on {
        Color::from_rgba(60, 110, 170, 255)
    } else if hover {
        Color::from_rgba(215, 222, 232, 255)
    } else {
        Color::from_rgba(235, 238, 242, 255)
    };
    draw_rectangle(x, y, w, h, fill);
    draw_rectangle_lines(x, y, w, h, 1.0, Color::from_rgba(120, 130, 145, 255));
    let tw = measure_text(label, font, 15, 1.0).width;
    text(label, x + 0.5 * (w - tw), y + 20.0, 15, font, if on { WHITE } else { BLACK });
    hover && is_mouse_button_pressed(MouseButton::Left)
}

/// A horizontal slider over `lo..hi`; returns the new value.
#[allow(clippy::too_many_arguments)]
fn slider(label: &str, value: f64, lo: f64, hi: f64, x: f32, y: f32, w: f32, font: Option<&Font>) -> f64 {
    text(label, x, y, 15, font, BLACK);
    let (ty, th) = (y + 12.0, 6.0);
    draw_rectangle(x, ty, w, th, Color::from_rgba(200, 205, 212, 255));
    let t = ((value - lo) / (hi - lo)).clamp(0.0, 1.0) as f32;
    draw_rectangle(x, ty, w * t, th, Color::from_rgba(60, 110, 170, 255));
    draw_circle(x + w * t, ty + 0.5 * th, 8.0, Color::from_rgba(40, 80, 140, 255));
    let (mx, my) = mouse_position();
    if is_mouse_button_down(MouseButton::Left) && mx >= x - 8.0 && mx <= x + w + 8.0 && (my - ty - 3.0).abs() < 12.0 {
        lo + (hi - lo) * (((mx - x) / w).clamp(0.0, 1.0) as f64)
    } else {
        value
    }
}

fn scene_style(sim: &Sim) -> Style {
    Style { width: SCENE.2 as u32, height: Some(SCENE.3 as u32), view: Some(sim.view), ..Style::default() }
}

/// The sigma1-strain curve with the theory line, in the box `(x, y, w, h)`.
fn draw_curve(sim: &Sim, p: &Params, (x, y, w, h): (f32, f32, f32, f32), font: Option<&Font>) {
    let theory = sim.theory_kpa(p);
    let e_max = sim.curve.iter().map(|c| c.0).fold(0.3, f64::max) * 1.05;
    let s_max = sim.curve.iter().map(|c| c.1).fold(theory * 1.3, f64::max) * 1.05;
    let (l, b) = (x + 52.0, y + h - 36.0);
    let (pw, ph) = (w - 64.0, h - 72.0);
    let px = |e: f64, s: f64| (l + (e / e_max) as f32 * pw, b - (s / s_max) as f32 * ph);
    draw_rectangle(x, y, w, h, WHITE);
    text("σ1 against axial strain", x + 8.0, y + 18.0, 16, font, BLACK);
    draw_line(l, b, l + pw, b, 1.5, BLACK);
    draw_line(l, b, l, b - ph, 1.5, BLACK);
    for k in 0..=5 {
        let e = e_max * k as f64 / 5.0;
        let (tx, _) = px(e, 0.0);
        draw_line(tx, b, tx, b + 4.0, 1.0, BLACK);
        text(&format!("{e:.2}"), tx - 14.0, b + 20.0, TICK_PX, font, DARKGRAY);
        let s = s_max * k as f64 / 5.0;
        let (_, ty) = px(0.0, s);
        draw_line(l - 4.0, ty, l, ty, 1.0, BLACK);
        text(&format!("{s:.0}"), x + 4.0, ty + 5.0, TICK_PX, font, DARKGRAY);
    }
    text("axial strain", l + 0.5 * pw - 35.0, y + h - 4.0, 14, font, BLACK);
    text("kPa", l + 6.0, y + 40.0, 13, font, DARKGRAY);
    // The theory: sigma1 at failure, a dashed line.
    let (_, ty) = px(0.0, theory);
    let mut xx = l;
    while xx < l + pw {
        draw_line(xx, ty, (xx + 8.0).min(l + pw), ty, 2.0, Color::from_rgba(200, 40, 40, 255));
        xx += 14.0;
    }
    let label = if sim.cfg.with_bag { "theory at bag breakage" } else { "theory, no bag: Kp σ2" };
    text(&format!("{label}: {theory:.0} kPa"), l + 8.0, ty - 6.0, 13, font, Color::from_rgba(200, 40, 40, 255));
    for pair in sim.curve.windows(2) {
        let (a, c) = (px(pair[0].0, pair[0].1), px(pair[1].0, pair[1].1));
        draw_line(a.0, a.1, c.0, c.1, 2.5, Color::from_rgba(30, 80, 160, 255));
    }
    if let Some((e, s)) = sim.first_break {
        let (bx, by) = px(e, s);
        draw_circle_lines(bx, by, 7.0, 2.0, Color::from_rgba(235, 30, 30, 255));
        text("bag breaks", bx + 10.0, by - 8.0, 13, font, Color::from_rgba(235, 30, 30, 255));
    }
}

fn draw_window(demo: &mut Demo, font: Option<&Font>) -> (bool, bool) {
    clear_background(Color::from_rgba(246, 247, 249, 255));
    let (mut step, mut rebuild) = (false, false);
    // The specimen.
    match &demo.state {
        State::Ready(sim) => {
            let (_, _, prims) = render::draw(&sim.scene(), &scene_style(sim));
            draw_prims(&prims, SCENE.0, SCENE.1, font);
            draw_curve(sim, &demo.params, CURVE, font);
        }
        State::Building(_, p) => {
            draw_rectangle(SCENE.0, SCENE.1, SCENE.2, SCENE.3, WHITE);
            let what = if p.bag { "soil in a bag" } else { "soil without a bag" };
            text(&format!("building the specimen: packing {what}"), 60.0, 300.0, 22, font, BLACK);
            text(&format!("and consolidating it to {:.0} kPa ...", p.confining_kpa), 60.0, 332.0, 22, font, BLACK);
        }
        State::Failed(e) => {
            draw_rectangle(SCENE.0, SCENE.1, SCENE.2, SCENE.3, WHITE);
            text("the run stopped:", 40.0, 300.0, 20, font, RED);
            for (k, line) in e.as_bytes().chunks(80).enumerate() {
                text(&String::from_utf8_lossy(line), 40.0, 330.0 + 22.0 * k as f32, 15, font, BLACK);
            }
        }
    }
    // The controls.
    let (x, w) = (SCENE.0 + SCENE.2 + 24.0, WIN.0 - SCENE.0 - SCENE.2 - 44.0);
    let p = &mut demo.params;
    text("Soilbag biaxial test", x, 34.0, 22, font, BLACK);
    p.confining_kpa = slider(
        &format!("confining pressure σ2: {:.0} kPa", p.confining_kpa),
        p.confining_kpa,
        10.0,
        150.0,
        x,
        64.0,
        w,
        font,
    )
    .round();
    let strength =
        slider(&format!("bag tensile strength: {:.0} N/m", p.strength), p.strength, 100.0, 1000.0, x, 104.0, w, font);
    p.strength = (strength / 10.0).round() * 10.0;
    let speed = slider(
        &format!("speed: {} steps a frame", p.steps_per_frame),
        p.steps_per_frame as f64,
        20.0,
        2000.0,
        x,
        144.0,
        w,
        font,
    );
    p.steps_per_frame = (speed / 10.0).round() as u64 * 10;
    let bw = (w - 20.0) / 3.0;
    if button(if demo.running { "pause" } else { "load" }, x, 178.0, bw, font, demo.running) {
        demo.running = !demo.running;
    }
    if button("step", x + bw + 10.0, 178.0, bw, font, false) {
        step = true;
    }
    if button("rebuild", x + 2.0 * (bw + 10.0), 178.0, bw, font, false) {
        rebuild = true;
    }
    if button(if p.bag { "bag: on" } else { "bag: off" }, x, 216.0, bw, font, p.bag) {
        p.bag = !p.bag;
        rebuild = true;
    }
    text("keys: space load/pause, S step,", x + bw + 10.0, 228.0, 13, font, DARKGRAY);
    text("R rebuild, B bag on/off, up/down σ2,", x + bw + 10.0, 243.0, 13, font, DARKGRAY);
    text("left/right strength, +/- speed", x + bw + 10.0, 258.0, 13, font, DARKGRAY);
    if let Some(sim) = demo.ready() {
        let w_ = sim.engine.world();
        let info = format!(
            "{} disks, {} bonds ({} broken), step {}, {:.0} fps",
            w_.particles.len(),
            w_.bonds.len(),
            w_.bonds.breaks.len(),
            w_.step,
            get_fps()
        );
        text(&info, x, 288.0, 13, font, DARKGRAY);
        // A line of its own: at the end of the line above it ran off the window.
        text(&format!("{} engine", demo.params.engine.name()), x, 304.0, 13, font, DARKGRAY);
    }
    let notes = [
        "What to watch:",
        "- Dark red lines are contact forces between",
        "  grains, wider for larger forces: under load",
        "  they line up into vertical force chains.",
        "- The bag's colour is its tension (colour bar):",
        "  as the bag flattens and widens, the soil",
        "  pushes it outwards and the tension grows.",
        "- A red ring marks a broken bond: the bag",
        "  bursts and σ1 falls.",
        "- The dashed red line is the theory's σ1 at",
        "  failure: Kp σ2 + 2T/B (Kp B/H - 1).",
        "- Try: no bag; a weaker bag; more pressure.",
        "- Loaded 40 times faster than the paper",
        "  preset: the mechanics, not its numbers.",
    ];
    for (k, line) in notes.iter().enumerate() {
        text(line, x, 332.0 + 20.0 * k as f32, 15, font, if k == 0 { BLACK } else { DARKGRAY });
    }
    (step, rebuild)
}

fn keys(demo: &mut Demo) -> (bool, bool) {
    let p = &mut demo.params;
    let mut rebuild = is_key_pressed(KeyCode::R);
    if is_key_pressed(KeyCode::Space) {
        demo.running = !demo.running;
    }
    if is_key_pressed(KeyCode::B) {
        p.bag = !p.bag;
        rebuild = true;
    }
    if is_key_pressed(KeyCode::Up) {
        p.confining_kpa = (p.confining_kpa + 5.0).min(150.0);
    }
    if is_key_pressed(KeyCode::Down) {
        p.confining_kpa = (p.confining_kpa - 5.0).max(10.0);
    }
    if is_key_pressed(KeyCode::Right) {
        p.strength = (p.strength + 50.0).min(1000.0);
    }
    if is_key_pressed(KeyCode::Left) {
        p.strength = (p.strength - 50.0).max(100.0);
    }
    if is_key_pressed(KeyCode::Equal) || is_key_pressed(KeyCode::KpAdd) {
        p.steps_per_frame = (p.steps_per_frame * 2).min(2000);
    }
    if is_key_pressed(KeyCode::Minus) || is_key_pressed(KeyCode::KpSubtract) {
        p.steps_per_frame = (p.steps_per_frame / 2).max(20);
    }
    (is_key_pressed(KeyCode::S), rebuild)
}

/// The teaching demo: a small soilbag compressed live in a window (keys: Space run/pause,
/// S step, R rebuild, B bag on/off, Up/Down confining pressure, Left/Right bag strength,
/// +/- speed).
#[derive(Debug, Parser)]
#[command(name = "teaching_demo", version)]
struct Options {
    /// Run the loading for --frames frames, save the window as PNG and exit (needs a
    /// display, e.g. Xvfb).
    #[arg(long, value_name = "FILE.png", conflicts_with = "offscreen")]
    screenshot: Option<PathBuf>,
    /// Run the same simulation without a window and draw the demo's panels into a PNG, with
    /// the same panels as SVG beside it (FILE.svg).
    #[arg(long, value_name = "FILE.png")]
    offscreen: Option<PathBuf>,
    /// Frames of loading for --screenshot and --offscreen.
    #[arg(long, value_name = "N", default_value = "60")]
    frames: u64,
    /// Steps per frame at the start.
    #[arg(long, value_name = "N", default_value = "400", value_parser = clap::value_parser!(u64).range(1..))]
    steps: u64,
    /// The engine, Rapier as every command's. Both give the same results bit for bit; the
    /// reference engine is about 3 times faster, for a livelier window.
    #[arg(long, default_value = "rapier", value_parser = soilbag::cli::options::parse_engine)]
    engine: EngineKind,
}

impl Options {
    fn params(&self) -> Params {
        Params { confining_kpa: 50.0, strength: 400.0, bag: true, steps_per_frame: self.steps, engine: self.engine }
    }
}

/// Prints `msg` and ends the demo with the exit code of a failed run.
fn fail(msg: &str) -> ! {
    eprintln!("error: {msg}");
    std::process::exit(3)
}

async fn window_main(opts: Options) {
    let font = load_ttf_font_from_bytes(FONT_BYTES).ok();
    let mut demo = Demo::new(opts.params());
    // A screenshot run loads from the start and stops after its frames.
    demo.running = opts.screenshot.is_some();
    loop {
        let (s1, r1) = keys(&mut demo);
        let (s2, r2) = draw_window(&mut demo, font.as_ref());
        if r1 || r2 {
            demo.rebuild();
        }
        demo.tick(s1 || s2);
        if let Some(path) = &opts.screenshot {
            if let State::Failed(e) = &demo.state {
                fail(&format!("the demo's run failed: {e}"));
            }
            if demo.frames_loaded >= opts.frames {
                // Draw the last state once more, then grab what is on the screen.
                draw_window(&mut demo, font.as_ref());
                let img = get_screen_data();
                let (w, h) = (img.width as usize, img.height as usize);
                let mut rgb = Vec::with_capacity(w * h * 3);
                for row in (0..h).rev() {
                    for px in img.bytes[row * w * 4..(row + 1) * w * 4].chunks_exact(4) {
                        rgb.extend_from_slice(&px[..3]);
                    }
                }
                soilbag::render::raster::write_png(path, w as u32, h as u32, &rgb)
                    .unwrap_or_else(|e| fail(&e.to_string()));
                let colours = soilbag::render::raster::distinct_colours(&rgb);
                let soil = soil_pixels(&rgb);
                println!("screenshot: {} ({w} x {h}, {colours} colours, {soil} soil px)", path.display());
                std::process::exit(0);
            }
        }
        next_frame().await;
    }
}

/// Pixels of the soil's colour: the specimen was drawn.
fn soil_pixels(rgb: &[u8]) -> usize {
    rgb.chunks_exact(3).filter(|p| *p == render::colours::SOIL).count()
}

/// The demo's panels without a window: the specimen and the curve, side by side.
fn offscreen(path: &std::path::Path, opts: &Options) {
    let p = opts.params();
    let mut sim = Sim::build(p).unwrap_or_else(|e| fail(&e.to_string()));
    for _ in 0..opts.frames {
        sim.load(&p, p.steps_per_frame).unwrap_or_else(|e| fail(&e.to_string()));
    }
    let (scene, style) = (sim.scene(), scene_style(&sim));
    let (w, sh, mut rgb) = render::render_rgb(&scene, &style);
    let theory = sim.theory_kpa(&p);
    let e_max = sim.curve.last().map(|c| c.0).unwrap_or(0.0).max(0.3);
    let plot = LinePlot::new("σ1 against axial strain", "axial strain", "σ1 (kPa)")
        .line("simulation", sim.curve.iter().copied())
        .dashed("theory at bag breakage", [(0.0, theory), (e_max, theory)])
        .legend(soilbag::plot::LegendPosition::LowerRight);
    // At least 3/4 of the width tall: the plot's text scales with the smaller of width / 600
    // and height / 450, and the window's panel height (260 px) would make its tick labels
    // 8 px, unreadable on a projector; so they are 18 px.
    let ph = (CURVE.3 as u32).max(w * 3 / 4);
    rgb.extend(plot.render_rgb(w, ph).unwrap_or_else(|e| fail(&e.to_string())));
    // The same two panels as SVG beside the PNG, as every figure of the library has.
    let (_, _, prims) = render::draw(&scene, &style);
    let plot_svg = plot.render_svg(w, ph).unwrap_or_else(|e| fail(&e.to_string()));
    let svg = render::svg::stack(w, &[(sh, &render::svg::to_svg(w, sh, &prims)), (ph, &plot_svg)]);
    let svg_path = soilbag::plot::svg_beside(path);
    let sh = sh + ph;
    soilbag::render::raster::write_png(path, w, sh, &rgb).unwrap_or_else(|e| fail(&e.to_string()));
    std::fs::write(&svg_path, svg).unwrap_or_else(|e| fail(&format!("{}: {e}", svg_path.display())));
    let colours = soilbag::render::raster::distinct_colours(&rgb);
    println!(
        "offscreen: {} and {} ({w} x {sh}, {colours} colours, {} soil px), {} engine, strain {:.3}, sigma1 {:.1} kPa, \
         {} bonds broken",
        path.display(),
        svg_path.display(),
        soil_pixels(&rgb),
        p.engine.name(),
        sim.strain(),
        sim.sigma.0,
        sim.engine.world().bonds.breaks.len()
    );
}

/// Ends the demo, with the exit code of bad input, when there is no display to open its
/// window on: what to do instead.
fn no_display(why: &str) -> ! {
    eprintln!(
        "error: the teaching demo's window needs a display ({why}); without one, draw its panels into a picture \
         with --offscreen FILE.png, or run the window under a virtual display: xvfb-run -a cargo run --release \
         --example teaching_demo --features viewer"
    );
    std::process::exit(2)
}

/// Where no display can be opened (no DISPLAY or WAYLAND_DISPLAY, or one that does not
/// answer, which the windowing library reports by a panic), [`no_display`] says so.
fn exit_cleanly_without_a_display() {
    #[cfg(all(unix, not(target_os = "macos")))]
    if std::env::var_os("DISPLAY").is_none() && std::env::var_os("WAYLAND_DISPLAY").is_none() {
        no_display("DISPLAY is not set");
    }
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let payload = info.payload();
        let text = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        if text.contains("XOpenDisplay") || text.contains("display") {
            no_display(&text);
        }
        default(info)
    }));
}

fn main() {
    let opts = Options::parse();
    if let Some(path) = opts.offscreen.clone() {
        offscreen(&path, &opts);
        return;
    }
    exit_cleanly_without_a_display();
    let conf = macroquad::window::Conf {
        window_title: "soilbag: teaching demo".into(),
        window_width: WIN.0 as i32,
        window_height: WIN.1 as i32,
        high_dpi: false,
        sample_count: 4,
        window_resizable: false,
        ..Default::default()
    };
    macroquad::Window::from_config(conf, window_main(opts));
}
