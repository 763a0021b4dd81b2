// The map: instanced hexagonal cells and instanced thick line segments
// (tours with direction arrows, the area outline).
//
// World coordinates are metres in the area's frame (x east, y north).
// `view` maps them to clip space of the map's viewport.

struct View {
    // Clip units per metre, x and y.
    clip_per_m: vec2<f32>,
    // Clip position of the world origin.
    clip_offset: vec2<f32>,
    // Viewport size in physical pixels.
    viewport_px: vec2<f32>,
    // Hexagon circumradius in metres.
    hex_radius_m: f32,
    // Physical pixels per point (line widths are given in points).
    pixels_per_point: f32,
    // Gap between neighbouring cells, in metres (0 when cells are tiny on screen).
    gap_m: f32,
    // 0: cells are hexagons (12 vertices); 1: cells are a few pixels wide and
    // drawn as the rectangles of a brick tiling with the same centres (6 vertices).
    cell_mode: u32,
    // The view's rotation (cosine, sine), applied before the scale.
    rotation: vec2<f32>,
    // Opacity of the cells (below 1 over a map background); markers stay opaque.
    cell_alpha: f32,
    // 1: the lattice pass draws the tours' legs between neighbouring cells.
    tour_links: u32,
    // Tour line width in points.
    tour_width_pt: f32,
    _pad: f32,
};

@group(0) @binding(0) var<uniform> view: View;

struct VertexOut {
    @builtin(position) position: vec4<f32>,
    @location(0) color: vec4<f32>,
};

fn clip_from_world(p: vec2<f32>) -> vec2<f32> {
    let r = view.rotation;
    let turned = vec2<f32>(r.x * p.x - r.y * p.y, r.y * p.x + r.x * p.y);
    return turned * view.clip_per_m + view.clip_offset;
}

// Unit hexagon corners at 90°, 150°, ..., 30° (pointy top).
const HEX_CORNERS = array<vec2<f32>, 6>(
    vec2<f32>(0.0, 1.0),
    vec2<f32>(-0.8660254, 0.5),
    vec2<f32>(-0.8660254, -0.5),
    vec2<f32>(0.0, -1.0),
    vec2<f32>(0.8660254, -0.5),
    vec2<f32>(0.8660254, 0.5),
);

// Two triangles of a brick d wide and 1.5·r high, in units of r.
const BRICK_CORNERS = array<vec2<f32>, 6>(
    vec2<f32>(-0.8660254, -0.75),
    vec2<f32>(0.8660254, -0.75),
    vec2<f32>(0.8660254, 0.75),
    vec2<f32>(-0.8660254, -0.75),
    vec2<f32>(0.8660254, 0.75),
    vec2<f32>(-0.8660254, 0.75),
);

// One cell per instance. Hexagon (pointy top): a fan of 4 triangles from
// corner 0, corners at 90°, 150°, ..., 30°. Far away: a 2-triangle rectangle
// d wide and 1.5·r high; those tile the plane around the same centres.
@vertex
fn vs_cell(
    @builtin(vertex_index) vertex: u32,
    @location(0) centre_m: vec2<f32>,
    @location(1) scale: f32,
    @location(2) color: vec4<f32>,
) -> VertexOut {
    let radius = max(view.hex_radius_m * scale - view.gap_m, 0.0);
    let triangle = vertex / 3u;
    let corner = vertex % 3u;
    let k = select(triangle + corner, 0u, corner == 0u);
    var corners = HEX_CORNERS;
    var bricks = BRICK_CORNERS;
    let unit = select(corners[min(k, 5u)], bricks[min(vertex, 5u)], view.cell_mode == 1u);
    let offset = unit * radius;
    var out: VertexOut;
    out.position = vec4<f32>(clip_from_world(centre_m + offset), 0.0, 1.0);
    out.color = vec4<f32>(color.rgb, color.a * select(1.0, view.cell_alpha, scale >= 1.0));
    return out;
}

// One segment per instance: a quad `style_pt.x` points wide (6 vertices) and,
// when `style_pt.y` (the arrow size) > 0 and the segment is long enough on
// screen, an arrow head at its middle pointing from a to b (3 vertices).
@vertex
fn vs_segment(
    @builtin(vertex_index) vertex: u32,
    @location(0) a_m: vec2<f32>,
    @location(1) b_m: vec2<f32>,
    @location(2) color: vec4<f32>,
    @location(3) style_pt: vec2<f32>,
) -> VertexOut {
    let half_px = view.viewport_px * 0.5;
    let a_px = clip_from_world(a_m) * half_px;
    let b_px = clip_from_world(b_m) * half_px;
    let delta = b_px - a_px;
    let len = length(delta);
    let dir = select(vec2<f32>(1.0, 0.0), delta / max(len, 1e-4), len > 1e-4);
    let normal = vec2<f32>(-dir.y, dir.x);
    // style_pt.y: > 0 a tour leg with an arrow head of that size, < 0 a
    // tour leg without one, 0 any other line.
    let arrow_px = max(style_pt.y, 0.0) * view.pixels_per_point;
    // Tour legs thin out when cells are tiny on screen, so a far view still
    // shows the cells' colours.
    let half_width = select(style_pt.x * view.pixels_per_point, tour_width_px(), style_pt.y != 0.0) * 0.5;

    // Quad corners as (t along, side): (0,-1) (1,-1) (1,1) (0,-1) (1,1) (0,1),
    // extended by half a width at both ends so joints close.
    let t = select(0.0, 1.0, vertex == 1u || vertex == 2u || vertex == 4u);
    let side = select(-1.0, 1.0, vertex == 2u || vertex == 4u || vertex == 5u);
    let quad = mix(a_px, b_px, t) + dir * ((t * 2.0 - 1.0) * half_width) + normal * (side * half_width);

    // Arrow head: tip, left wing, right wing (collapsed when not shown).
    let size = select(0.0, arrow_px, arrow_px > 0.0 && len > arrow_px * 2.5);
    let mid = (a_px + b_px) * 0.5;
    let back = mid - dir * (size * 0.4);
    let wing = normal * (size * 0.5);
    let head = select(select(back - wing, back + wing, vertex == 7u), mid + dir * (size * 0.6), vertex == 6u);

    let is_quad = vertex < 6u;
    let p = select(head, quad, is_quad);
    // A hidden arrow head is pushed out of the depth range and clipped, never
    // left as a zero-area triangle (which made lavapipe drop the whole instance).
    let hidden = !is_quad && size == 0.0;
    var out: VertexOut;
    out.position = vec4<f32>(p / half_px, select(0.0, 2.0, hidden), 1.0);
    out.color = color;
    return out;
}

// Width in pixels of a tour line: its width in points, thinned when cells
// are tiny on screen.
fn tour_width_px() -> f32 {
    let cell_px = view.hex_radius_m * view.clip_per_m.x * view.viewport_px.x * 0.5;
    return min(view.tour_width_pt * view.pixels_per_point, max(cell_px * 0.3, 0.6));
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    return in.color;
}

// The lattice pass: the cells of a large grid in one fragment pass over the
// viewport, whatever their number. Each pixel finds its lattice cell by
// hexagon rounding and looks its owner up in the owner texture.

struct Lattice {
    // World position (metres) of lattice position (0, 0).
    origin_m: vec2<f32>,
    // Hexagon circumradius in metres.
    radius_m: f32,
    // Lowest doubled column and row of any cell.
    hx_first: i32,
    row_first: i32,
    // Columns per lattice row, lattice rows, texels per texture row.
    columns: u32,
    rows: u32,
    texture_width: u32,
    // Colour index of UAV 0's first tour shade (UAV u, shade s: first + 3u + s).
    tour_palette_first: u32,
    _pad1: u32,
    _pad2: u32,
    _pad3: u32,
};

@group(1) @binding(0) var<uniform> lattice: Lattice;
// Owner code per lattice position: 0 no cell, 1 unassigned, 2 sink, 3 + u UAV u.
@group(1) @binding(1) var owners: texture_2d<u32>;
// Colour of each owner code, then three tour shades per UAV (one row).
@group(1) @binding(2) var colours: texture_2d<f32>;
// Tour links per lattice position: bit k (k < 6) set when the tour runs to
// the neighbour in direction k (east, then counter-clockwise); bits 6-7 the
// sortie's shade.
@group(1) @binding(3) var links: texture_2d<u32>;

// Unit vectors to the six neighbours, east then counter-clockwise.
const NEIGHBOUR_DIRS = array<vec2<f32>, 6>(
    vec2<f32>(1.0, 0.0),
    vec2<f32>(0.5, 0.8660254),
    vec2<f32>(-0.5, 0.8660254),
    vec2<f32>(-1.0, 0.0),
    vec2<f32>(-0.5, -0.8660254),
    vec2<f32>(0.5, -0.8660254),
);

// Whether `off` (metres from the centre of a cell of circumradius `radius`)
// lies on one of the cell's tour links in `link`: the half legs from the
// centre to the shared edges' midpoints, where the neighbours' halves go on.
fn on_link(off: vec2<f32>, link: u32, radius: f32) -> bool {
    let half_width_m = tour_width_px() * 0.5 / (view.clip_per_m.x * view.viewport_px.x * 0.5);
    let reach = radius * 0.8660254;
    var dirs = NEIGHBOUR_DIRS;
    var hit = false;
    for (var k = 0u; k < 6u; k = k + 1u) {
        if ((link & (1u << k)) != 0u) {
            let t = clamp(dot(off, dirs[k]), 0.0, reach);
            hit = hit || length(off - dirs[k] * t) <= half_width_m;
        }
    }
    return hit;
}

struct LatticeOut {
    @builtin(position) position: vec4<f32>,
    @location(0) clip: vec2<f32>,
};

// One triangle that covers the viewport.
@vertex
fn vs_lattice(@builtin(vertex_index) vertex: u32) -> LatticeOut {
    let x = select(-1.0, 3.0, vertex == 1u);
    let y = select(-1.0, 3.0, vertex == 2u);
    var out: LatticeOut;
    out.position = vec4<f32>(x, y, 0.0, 1.0);
    out.clip = vec2<f32>(x, y);
    return out;
}

@fragment
fn fs_lattice(in: LatticeOut) -> @location(0) vec4<f32> {
    // Clip space back to world metres (the inverse of clip_from_world).
    let turned = (in.clip - view.clip_offset) / view.clip_per_m;
    let r = view.rotation;
    let p = vec2<f32>(r.x * turned.x + r.y * turned.y, -r.y * turned.x + r.x * turned.y);
    let rel = p - lattice.origin_m;
    let radius = lattice.radius_m;
    // Fractional cube coordinates, rounded to the nearest hexagon.
    let fq = (0.57735027 * rel.x - rel.y / 3.0) / radius;
    let fs = (2.0 / 3.0) * rel.y / radius;
    let ft = -fq - fs;
    var rq = round(fq);
    var rs = round(fs);
    let rt = round(ft);
    let dq = abs(rq - fq);
    let ds = abs(rs - fs);
    let dt = abs(rt - ft);
    if (dq > ds && dq > dt) {
        rq = -rs - rt;
    } else if (ds > dt) {
        rs = -rq - rt;
    }
    let row = i32(rs);
    let hx = 2 * i32(rq) + row;
    let ri = row - lattice.row_first;
    let ci = hx - lattice.hx_first;
    if (ri < 0 || ri >= i32(lattice.rows) || ci < 0 || (ci >> 1u) >= i32(lattice.columns)) {
        discard;
    }
    let linear = u32(ri) * lattice.columns + u32(ci >> 1u);
    let texel = vec2<i32>(i32(linear % lattice.texture_width), i32(linear / lattice.texture_width));
    let code = textureLoad(owners, texel, 0).r;
    if (code == 0u) {
        discard;
    }
    // The gap between cells: inside the hexagon shrunk by gap_m, as the
    // instanced cells are.
    let centre = lattice.origin_m + vec2<f32>(f32(hx) * radius * 0.8660254, f32(row) * 1.5 * radius);
    let off = p - centre;
    // Tour lines cross the gaps. Where cells are below a few pixels their
    // legs blur into a texture: the lines fade into the cells' colour then,
    // so that far views still show whose cells are whose.
    var line = 0.0;
    var tour = vec3<f32>(0.0);
    if (view.tour_links != 0u && code >= 3u) {
        let link = textureLoad(links, texel, 0).r;
        if ((link & 63u) != 0u && on_link(off, link, radius)) {
            let index = lattice.tour_palette_first + 3u * (code - 3u) + (link >> 6u);
            tour = textureLoad(colours, vec2<i32>(i32(index), 0), 0).rgb;
            let cell_px = radius * view.clip_per_m.x * view.viewport_px.x * 0.5;
            line = clamp(cell_px / 1.5, 0.3, 1.0);
        }
    }
    let apothem = max(radius - view.gap_m, 0.0) * 0.8660254;
    let edge = max(abs(off.x), max(abs(0.5 * off.x + 0.8660254 * off.y), abs(0.5 * off.x - 0.8660254 * off.y)));
    let in_gap = edge > apothem;
    if (in_gap && line == 0.0) {
        discard;
    }
    let colour = textureLoad(colours, vec2<i32>(i32(code), 0), 0);
    let cell = select(vec4<f32>(colour.rgb, colour.a * view.cell_alpha), vec4<f32>(tour, 0.0), in_gap);
    return mix(cell, vec4<f32>(tour, 1.0), line);
}
