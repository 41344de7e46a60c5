//! Lays a scene out into primitives: the disks, chains, bonds and walls in the view, the
//! caption, the legend and the tension colour bar.

use crate::math::Vec2;

use super::{colours, group_colour, tension_colour, Anchor, Prim, Scene, Style, View};

/// The pixel size of a picture of `scene` in `style`.
pub fn image_size(scene: &Scene, style: &Style) -> (u32, u32) {
    let l = Layout::new(scene, style);
    (l.width, l.height)
}

/// Where things go in a picture.
struct Layout {
    width: u32,
    height: u32,
    /// Pixels per unit of the base 640-px design.
    s: f32,
    view: View,
    /// Pixel box of the scene: left, top, width, height.
    area: (f32, f32, f32, f32),
    colour_bar: bool,
}

impl Layout {
    fn new(scene: &Scene, style: &Style) -> Layout {
        let width = style.width.max(160);
        // Text and line sizes follow the width, but stay readable on narrow pictures.
        let s = (width as f32 / 640.0).max(0.75);
        let colour_bar = !scene.bonds.is_empty() && scene.tension_scale > 0.0;
        let (top, bottom, left) = (50.0 * s, 24.0 * s, 8.0 * s);
        let right = if colour_bar { 88.0 * s } else { 8.0 * s };
        let aw = width as f32 - left - right;
        let mut view = style
            .view
            .or_else(|| scene.extent().map(|v| v.padded(0.04, 0.06)))
            .unwrap_or(View { lo: Vec2::new(0.0, 0.0), hi: Vec2::new(1.0, 1.0) });
        let (ah, height) = match style.height {
            Some(h) => {
                let ah = (h as f32 - top - bottom).max(16.0);
                view = view.with_aspect((aw / ah) as f64);
                (ah, h)
            }
            None => {
                // Stills of a tall or a flat specimen keep a sensible shape.
                let aspect = (view.width() / view.height()).clamp(0.6, 4.0);
                view = view.with_aspect(aspect);
                let ah = (aw as f64 / aspect) as f32;
                (ah, (top + ah + bottom).round() as u32)
            }
        };
        Layout { width, height, s, view, area: (left, top, aw, ah), colour_bar }
    }

    fn px(&self, p: Vec2) -> (f32, f32) {
        let (l, t, w, h) = self.area;
        let x = l + ((p.x - self.view.lo.x) / self.view.width()) as f32 * w;
        let y = t + ((self.view.hi.y - p.y) / self.view.height()) as f32 * h;
        (x, y)
    }

    fn scale(&self) -> f32 {
        self.area.2 / self.view.width() as f32
    }
}

/// Lays `scene` out in `style`: the image size and its primitives, back to front.
pub fn draw(scene: &Scene, style: &Style) -> (u32, u32, Vec<Prim>) {
    let l = Layout::new(scene, style);
    let s = l.s;
    let k = l.scale();
    let mut out = vec![Prim::Rect { x: 0.0, y: 0.0, w: l.width as f32, h: l.height as f32, fill: colours::BACKGROUND }];
    let (ax, ay, aw, ah) = l.area;
    let visible = |x: f32, y: f32, r: f32| x + r >= ax && x - r <= ax + aw && y + r >= ay && y - r <= ay + ah;
    // Walls first, clipped to the scene box: the bag lies against them.
    for (a, b) in &scene.walls {
        if let Some((a, b)) = clip(l.px(*a), l.px(*b), (ax, ay, aw, ah)) {
            out.push(Prim::Line { a, b, width: 3.0 * s, colour: colours::WALL, alpha: 1.0 });
        }
    }
    // Disks, bag disks last so that they sit on the soil.
    let bag_group = scene.group_names.iter().position(|n| n == "bag").map(|g| g as u16);
    let mut soil_r = (0.0f64, 0usize);
    for pass in 0..2 {
        for d in &scene.disks {
            if (Some(d.group) == bag_group) != (pass == 1) {
                continue;
            }
            let (x, y) = l.px(d.pos);
            let r = (d.radius as f32 * k).max(0.6);
            if !visible(x, y, r) {
                continue;
            }
            if pass == 0 {
                soil_r = (soil_r.0 + r as f64, soil_r.1 + 1);
            }
            let name = scene.group_names.get(d.group as usize).map(String::as_str).unwrap_or("");
            out.push(Prim::Disk { x, y, r, fill: group_colour(d.group, name) });
        }
    }
    // The force chains: line width in proportion to the force, up to a grain's radius.
    if style.contacts && !scene.contacts.is_empty() {
        let mean_r = if soil_r.1 > 0 { (soil_r.0 / soil_r.1 as f64) as f32 } else { 3.0 * s };
        let max_w = (0.7 * mean_r).clamp(1.2, 5.0 * s);
        let fs = style.force_scale.unwrap_or(4.0 * scene.mean_force());
        if fs > 0.0 {
            for c in &scene.contacts {
                let f = (c.force / fs).min(1.25) as f32;
                let w = max_w * f;
                if w < 0.15 {
                    continue;
                }
                let (a, b) = (l.px(c.a), l.px(c.b));
                if !visible(a.0, a.1, 0.0) && !visible(b.0, b.1, 0.0) {
                    continue;
                }
                let (width, alpha) = if w < 1.0 { (1.0, w) } else { (w, 1.0) };
                out.push(Prim::Line { a, b, width, colour: colours::CHAIN, alpha: alpha * 0.9 });
            }
        }
    }
    // Bonds by tension, then the breaks.
    for bd in &scene.bonds {
        let (a, b) = (l.px(bd.a), l.px(bd.b));
        if bd.broken {
            continue;
        }
        let width = (0.5 * (bd.a - bd.b).norm() as f32 * k) + (3.0 * s).max(2.0);
        out.push(Prim::Line { a, b, width, colour: tension_colour(bd.tension, scene.tension_scale), alpha: 1.0 });
    }
    for p in &scene.breaks {
        let (x, y) = l.px(*p);
        out.push(Prim::Ring { x, y, r: 7.0 * s, width: 2.0 * s, colour: colours::BROKEN });
    }
    // Margins above and below are cleared again so that nothing spills into the text.
    let bg = colours::BACKGROUND;
    out.push(Prim::Rect { x: 0.0, y: 0.0, w: l.width as f32, h: ay, fill: bg });
    out.push(Prim::Rect { x: 0.0, y: ay + ah, w: l.width as f32, h: l.height as f32 - ay - ah, fill: bg });
    out.push(Prim::Rect { x: ax + aw, y: 0.0, w: l.width as f32 - ax - aw, h: l.height as f32, fill: bg });
    caption(&mut out, scene, &l);
    legend(&mut out, scene, &l, bag_group);
    if l.colour_bar {
        colour_bar(&mut out, scene.tension_scale, &l);
    }
    (l.width, l.height, out)
}

fn caption(out: &mut Vec<Prim>, scene: &Scene, l: &Layout) {
    let s = l.s;
    let c = &scene.caption;
    let text = |x: f32, y: f32, size: f32, t: String| Prim::Text {
        x,
        y,
        size: size * s,
        anchor: Anchor::Start,
        vertical: false,
        colour: colours::TEXT,
        text: t,
    };
    out.push(text(10.0 * s, 20.0 * s, 17.0, c.title.clone()));
    let mut parts = vec![format!("t = {:.4} s", c.time)];
    if let Some(e) = c.strain {
        parts.push(format!("strain {:.3}", e));
    }
    if let Some(v) = c.sigma1_kpa {
        parts.push(format!("σ1 = {v:.1} kPa"));
    }
    if let Some(v) = c.sigma2_kpa {
        parts.push(format!("σ2 = {v:.1} kPa"));
    }
    if !scene.bonds.is_empty() {
        let broken = scene.bonds.iter().filter(|b| b.broken).count();
        let tmax = scene.bonds.iter().map(|b| b.tension).fold(0.0, f64::max);
        parts.push(format!("max T = {tmax:.0} N/m"));
        parts.push(format!("{broken} bond{} broken", if broken == 1 { "" } else { "s" }));
    }
    out.push(text(10.0 * s, 41.0 * s, 13.5, parts.join("   ")));
}

fn legend(out: &mut Vec<Prim>, scene: &Scene, l: &Layout, bag_group: Option<u16>) {
    let s = l.s;
    let y = l.area.1 + l.area.3 + 16.0 * s;
    let mut x = 12.0 * s;
    let label = |out: &mut Vec<Prim>, x: &mut f32, t: &str| {
        out.push(Prim::Text {
            x: *x,
            y: y + 4.5 * s,
            size: 12.5 * s,
            anchor: Anchor::Start,
            vertical: false,
            colour: colours::TEXT,
            text: t.to_string(),
        });
        *x += (t.chars().count() as f32 * 7.0 + 18.0) * s;
    };
    let mut groups: Vec<u16> = scene.disks.iter().map(|d| d.group).collect();
    groups.sort_unstable();
    groups.dedup();
    for g in groups {
        let name = scene.group_names.get(g as usize).cloned().unwrap_or_else(|| format!("group {g}"));
        let fill = if Some(g) == bag_group && !scene.bonds.is_empty() {
            tension_colour(0.5 * scene.tension_scale, scene.tension_scale)
        } else {
            group_colour(g, &name)
        };
        out.push(Prim::Disk { x: x + 5.0 * s, y, r: 5.0 * s, fill });
        x += 14.0 * s;
        let t = if Some(g) == bag_group && !scene.bonds.is_empty() { format!("{name} (bonds)") } else { name };
        label(out, &mut x, &t);
    }
    if !scene.contacts.is_empty() {
        out.push(Prim::Line { a: (x, y), b: (x + 18.0 * s, y), width: 3.0 * s, colour: colours::CHAIN, alpha: 0.9 });
        x += 24.0 * s;
        label(out, &mut x, "contact force");
    }
    if !scene.breaks.is_empty() {
        out.push(Prim::Ring { x: x + 6.0 * s, y, r: 6.0 * s, width: 2.0 * s, colour: colours::BROKEN });
        x += 19.0 * s;
        label(out, &mut x, "broken bond");
    }
    if !scene.walls.is_empty() {
        out.push(Prim::Line { a: (x, y), b: (x + 18.0 * s, y), width: 3.0 * s, colour: colours::WALL, alpha: 1.0 });
        x += 24.0 * s;
        label(out, &mut x, "wall");
    }
}

fn colour_bar(out: &mut Vec<Prim>, scale: f64, l: &Layout) {
    let s = l.s;
    let (ax, ay, aw, ah) = l.area;
    let x = ax + aw + 14.0 * s;
    let (top, h) = (ay + 8.0 * s, (ah - 16.0 * s).max(20.0));
    let w = 14.0 * s;
    const STEPS: usize = 64;
    for i in 0..STEPS {
        let t = (i as f64 + 0.5) / STEPS as f64;
        let y0 = top + h * (1.0 - (i + 1) as f32 / STEPS as f32);
        out.push(Prim::Rect { x, y: y0.floor(), w, h: (h / STEPS as f32).ceil() + 1.0, fill: tension_colour(t, 1.0) });
    }
    let txt = |x: f32, y: f32, t: String, anchor: Anchor, vertical: bool| Prim::Text {
        x,
        y,
        size: 12.0 * s,
        anchor,
        vertical,
        colour: colours::TEXT,
        text: t,
    };
    for k in 0..=4 {
        let v = scale * k as f64 / 4.0;
        let y = top + h * (1.0 - k as f32 / 4.0);
        out.push(Prim::Line { a: (x + w, y), b: (x + w + 4.0 * s, y), width: 1.0, colour: colours::TEXT, alpha: 1.0 });
        out.push(txt(x + w + 6.0 * s, y + 4.0 * s, format!("{v:.0}"), Anchor::Start, false));
    }
    out.push(txt(l.width as f32 - 8.0 * s, top + 0.5 * h, "bond tension (N/m)".into(), Anchor::Middle, true));
}

/// Clips the segment `a`-`b` to the box `(left, top, width, height)`, with the plots' clipping.
fn clip(a: (f32, f32), b: (f32, f32), (x, y, w, h): (f32, f32, f32, f32)) -> Option<((f32, f32), (f32, f32))> {
    let wide = |p: (f32, f32)| (p.0 as f64, p.1 as f64);
    let (x, y, w, h) = (x as f64, y as f64, w as f64, h as f64);
    let [a, b] = crate::plot::clip_segment(wide(a), wide(b), (x, x + w), (y, y + h))?;
    let narrow = |p: (f64, f64)| (p.0 as f32, p.1 as f32);
    Some((narrow(a), narrow(b)))
}
