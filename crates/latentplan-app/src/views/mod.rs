//! The views (one file each) and the drawing helpers they share.

pub mod arena;
pub mod causes;
pub mod export;
pub mod gallery;
pub mod joint;
pub mod latent;
pub mod manifold;
pub mod metrics;
pub mod planning;
pub mod predict;
pub mod replay;
pub mod section;
pub mod teach;
pub mod workspace;

use egui::emath::RectTransform;
use egui::{Color32, Pos2, Rect, Response, Sense, Stroke, Ui, Vec2, pos2, vec2};
use glam::DVec2;

/// Pointer hit radius of handles in points (generous, for touch).
pub const HANDLE_HIT: f32 = 16.0;
/// Drawn radius of handles.
pub const HANDLE_R: f32 = 7.0;

/// A canvas: its response, a clipped painter and the world → screen transform.
pub struct Canvas {
    /// Interaction on the whole canvas.
    pub response: Response,
    /// Painter clipped to the canvas.
    pub painter: egui::Painter,
    /// World → screen. World `y` points up: `world` is given with `min.y` the top edge.
    pub to_screen: RectTransform,
}

impl Canvas {
    /// Screen position of a world point.
    pub fn pos(&self, p: DVec2) -> Pos2 {
        self.to_screen.transform_pos(pos2(p.x as f32, p.y as f32))
    }

    /// World point of a screen position.
    pub fn world(&self, p: Pos2) -> DVec2 {
        let w = self.to_screen.inverse().transform_pos(p);
        DVec2::new(f64::from(w.x), f64::from(w.y))
    }

    /// Screen points per world unit along x.
    pub fn scale(&self) -> f32 {
        self.to_screen.scale().x.abs()
    }

    /// The screen rect of a world box.
    pub fn rect(&self, min: DVec2, max: DVec2) -> Rect {
        Rect::from_two_pos(self.pos(min), self.pos(max))
    }

    /// The world position under the pointer, when it is over the canvas.
    pub fn hover_world(&self) -> Option<DVec2> {
        self.response.hover_pos().map(|p| self.world(p))
    }
}

/// Allocates a canvas of the largest size with the aspect of `world` (width / height in world
/// units) that fits `max`, centred in the row. `world` has its top edge at `min.y`.
pub fn canvas(ui: &mut Ui, label: &str, x: (f64, f64), y: (f64, f64), max: Vec2) -> Canvas {
    let aspect = ((x.1 - x.0) / (y.1 - y.0)) as f32;
    let w = max.x.min(max.y * aspect).max(60.0);
    let size = vec2(w, w / aspect);
    let (response, painter) = ui.allocate_painter(size, Sense::click_and_drag());
    let response = response.on_hover_cursor(egui::CursorIcon::Crosshair);
    response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Canvas, true, label));
    let world = Rect::from_min_max(pos2(x.0 as f32, y.1 as f32), pos2(x.1 as f32, y.0 as f32));
    let to_screen = RectTransform::from_to(world, response.rect);
    Canvas {
        response,
        painter,
        to_screen,
    }
}

/// Uploads a view's raster (pixel-exact, no smoothing) into `texture`, creating it the first
/// time.
pub fn upload(
    ui: &Ui,
    texture: &mut Option<egui::TextureHandle>,
    name: &str,
    image: egui::ColorImage,
) {
    let options = egui::TextureOptions::NEAREST;
    match texture {
        Some(t) => t.set(image, options),
        None => *texture = Some(ui.ctx().load_texture(name, image, options)),
    }
}

/// Paints a view's raster over the whole canvas `rect`.
pub fn paint_texture(painter: &egui::Painter, texture: Option<&egui::TextureHandle>, rect: Rect) {
    if let Some(t) = texture {
        let uv = Rect::from_min_max(pos2(0.0, 0.0), pos2(1.0, 1.0));
        painter.image(t.id(), rect, uv, Color32::WHITE);
    }
}

/// The colours of the views, for the current theme.
#[derive(Debug, Clone, Copy)]
pub struct Palette {
    /// Canvas background.
    pub bg: Color32,
    /// Faint grid lines.
    pub grid: Color32,
    /// Occupied cells / C-space obstacles.
    pub obstacle: Color32,
    /// Shape outlines.
    pub outline: Color32,
    /// The start.
    pub start: Color32,
    /// The goal.
    pub goal: Color32,
    /// The path.
    pub path: Color32,
    /// A collision.
    pub collision: Color32,
    /// The animated arm.
    pub arm: Color32,
    /// The hover ghost.
    pub ghost: Color32,
    /// Text on canvases.
    pub text: Color32,
    /// The keep-out zone.
    pub keep_out: Color32,
}

impl Palette {
    /// The palette for `ui`'s theme.
    pub fn of(ui: &Ui) -> Self {
        if ui.visuals().dark_mode {
            Palette::DARK
        } else {
            Palette::LIGHT
        }
    }

    /// The dark theme's colours.
    pub const DARK: Palette = Palette {
        bg: Color32::from_gray(24),
        grid: Color32::from_gray(45),
        obstacle: Color32::from_gray(105),
        outline: Color32::from_rgb(230, 230, 230),
        start: Color32::from_rgb(80, 200, 120),
        goal: Color32::from_rgb(255, 150, 60),
        path: Color32::from_rgb(110, 170, 255),
        collision: Color32::from_rgb(255, 70, 70),
        arm: Color32::from_rgb(240, 240, 240),
        ghost: Color32::from_rgba_unmultiplied_const(200, 200, 255, 110),
        text: Color32::from_gray(210),
        keep_out: Color32::from_rgba_unmultiplied_const(220, 60, 60, 45),
    };

    /// The light theme's colours.
    pub const LIGHT: Palette = Palette {
        bg: Color32::from_gray(252),
        grid: Color32::from_gray(228),
        obstacle: Color32::from_gray(150),
        outline: Color32::from_gray(30),
        start: Color32::from_rgb(20, 150, 70),
        goal: Color32::from_rgb(220, 100, 0),
        path: Color32::from_rgb(30, 90, 220),
        collision: Color32::from_rgb(220, 0, 0),
        arm: Color32::from_gray(20),
        ghost: Color32::from_rgba_unmultiplied_const(60, 60, 140, 90),
        text: Color32::from_gray(40),
        keep_out: Color32::from_rgba_unmultiplied_const(220, 40, 40, 40),
    };

    /// Colour of one end.
    pub fn end(&self, end: crate::doc::End) -> Color32 {
        match end {
            crate::doc::End::Start => self.start,
            crate::doc::End::Goal => self.goal,
        }
    }
}

/// The 2-D colour map of the latent square (the paper's Fig. 4 colouring): bilinear between
/// blue (0, 0), red (1, 0), green (0, 1) and yellow (1, 1).
pub fn latent_color(z: DVec2) -> Color32 {
    const C00: [f64; 3] = [40.0, 90.0, 220.0];
    const C10: [f64; 3] = [225.0, 45.0, 60.0];
    const C01: [f64; 3] = [30.0, 190.0, 120.0];
    const C11: [f64; 3] = [250.0, 215.0, 40.0];
    let (u, v) = (z.x.clamp(0.0, 1.0), z.y.clamp(0.0, 1.0));
    let ch = |k: usize| {
        let c = C00[k] * (1.0 - u) * (1.0 - v)
            + C10[k] * u * (1.0 - v)
            + C01[k] * (1.0 - u) * v
            + C11[k] * u * v;
        c.round().clamp(0.0, 255.0) as u8
    };
    Color32::from_rgb(ch(0), ch(1), ch(2))
}

/// A draggable round handle: filled disk with a ring, bigger when hovered or dragged.
pub fn handle(painter: &egui::Painter, at: Pos2, color: Color32, hot: bool, label: &str) {
    let r = handle_radius(hot);
    painter.circle_filled(at, r, color);
    painter.circle_stroke(at, r, Stroke::new(1.5, Color32::WHITE));
    if !label.is_empty() {
        let (label_at, align) = handle_label_anchor(painter, at, hot, label);
        plate_text(painter, label_at, align, label, 12.0);
    }
}

fn handle_radius(hot: bool) -> f32 {
    if hot { HANDLE_R * 1.35 } else { HANDLE_R }
}

/// Where [`handle`] anchors its label: up and to the right of the handle; mirrored where that
/// would leave the view.
fn handle_label_anchor(
    painter: &egui::Painter,
    at: Pos2,
    hot: bool,
    label: &str,
) -> (Pos2, egui::Align2) {
    let r = handle_radius(hot);
    let size = painter
        .layout_no_wrap(
            label.to_owned(),
            egui::FontId::proportional(12.0),
            Color32::WHITE,
        )
        .size()
        + vec2(4.0, 4.0);
    let clip = painter.clip_rect();
    let left = at.x + r + 3.0 + size.x > clip.max.x;
    let below = at.y - r - 3.0 - size.y < clip.min.y;
    let offset = vec2(
        if left { -r - 3.0 } else { r + 3.0 },
        if below { r + 3.0 } else { -r - 3.0 },
    );
    let align = egui::Align2([
        if left {
            egui::Align::Max
        } else {
            egui::Align::Min
        },
        if below {
            egui::Align::Min
        } else {
            egui::Align::Max
        },
    ]);
    (at + offset, align)
}

/// The area [`handle`] paints: its disk and its label's plate.
pub fn handle_rects(painter: &egui::Painter, at: Pos2, hot: bool, label: &str) -> [egui::Rect; 2] {
    let disk = egui::Rect::from_center_size(at, Vec2::splat(2.0 * handle_radius(hot) + 1.5));
    let plate = if label.is_empty() {
        disk
    } else {
        let (label_at, align) = handle_label_anchor(painter, at, hot, label);
        plate_rect(painter, label_at, align, label, 12.0)
    };
    [disk, plate]
}

/// A small × marker.
pub fn cross(painter: &egui::Painter, at: Pos2, size: f32, stroke: Stroke) {
    painter.line_segment([at + vec2(-size, -size), at + vec2(size, size)], stroke);
    painter.line_segment([at + vec2(-size, size), at + vec2(size, -size)], stroke);
}

/// `a` blended toward `b` by `t` (opaque).
pub fn mix(a: Color32, b: Color32, t: f32) -> Color32 {
    let l = |x: u8, y: u8| (f32::from(x) * (1.0 - t) + f32::from(y) * t).round() as u8;
    Color32::from_rgb(l(a.r(), b.r()), l(a.g(), b.g()), l(a.b(), b.b()))
}

/// What a view showing the scene's map says where the map shown is not the one the user
/// asked for: the generator's while the exact chart is built, or the coarse grid (`short`: in
/// few words, for a narrow view).
pub fn map_badge(doc: &crate::doc::Doc, short: bool) -> Option<String> {
    let waiting = doc.pipe.chart == crate::pipeline::ChartState::Waiting;
    let n = doc.pipe.grid_n();
    Some(match (waiting, doc.interacting(), short) {
        (true, true, false) => "generator's map: the chart follows when the edit ends".to_owned(),
        (true, false, false) => "generator's map while the exact chart is built".to_owned(),
        (true, _, true) => "generator's map: chart next".to_owned(),
        (false, ..) if n > 0 && n < crate::pipeline::FULL => {
            if short {
                format!("coarse {n} × {n}")
            } else {
                format!("coarse map {n} × {n}: the full one follows")
            }
        }
        _ => return None,
    })
}

/// Paints [`map_badge`] at the top centre of `rect` (clear of the axis labels in the corners),
/// in few words where the view is narrow.
pub fn paint_map_badge(painter: &egui::Painter, rect: egui::Rect, doc: &crate::doc::Doc) {
    if let Some(text) = map_badge(doc, rect.width() < 420.0) {
        plate_text(
            painter,
            rect.center_top() + egui::vec2(0.0, 4.0),
            egui::Align2::CENTER_TOP,
            &text,
            11.0,
        );
    }
}

/// Text on a translucent dark plate, readable over any colour.
pub fn plate_text(painter: &egui::Painter, at: Pos2, align: egui::Align2, text: &str, size: f32) {
    let galley = painter.layout_no_wrap(
        text.to_owned(),
        egui::FontId::proportional(size),
        Color32::WHITE,
    );
    let rect = plate_of(painter, at, align, galley.size());
    painter.rect_filled(rect, 3.0, Color32::from_black_alpha(150));
    painter.galley(rect.min + vec2(2.0, 2.0), galley, Color32::WHITE);
}

/// The plate [`plate_text`] paints for `text`.
pub fn plate_rect(
    painter: &egui::Painter,
    at: Pos2,
    align: egui::Align2,
    text: &str,
    size: f32,
) -> egui::Rect {
    let galley = painter.layout_no_wrap(
        text.to_owned(),
        egui::FontId::proportional(size),
        Color32::WHITE,
    );
    plate_of(painter, at, align, galley.size())
}

/// A text plate of `text_size` anchored at `at`, kept inside the view.
fn plate_of(painter: &egui::Painter, at: Pos2, align: egui::Align2, text_size: Vec2) -> egui::Rect {
    let rect = align.anchor_size(at, text_size).expand(2.0);
    let clip = painter.clip_rect();
    let shift = vec2(
        (clip.min.x - rect.min.x).max(0.0) + (clip.max.x - rect.max.x).min(0.0),
        (clip.min.y - rect.min.y).max(0.0) + (clip.max.y - rect.max.y).min(0.0),
    );
    rect.translate(shift)
}
