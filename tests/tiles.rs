//! The map background against a loopback tile server: the right tiles lie
//! under known places, the plan's cells line up with them, the disk cache
//! serves a second start without the server, and a dead server leaves the
//! plan drawn with a quiet notice. Pictures go through the same path as
//! File → Export image… and `hexfleet-app --render`.
#![allow(clippy::unwrap_used)]

mod common;

use std::sync::Arc;

use common::tiles::{BORDER, TileServer, temp_dir, tile_colour};
use glam::DVec2;
use hexfleet_app::render::scene::{MapView, Scene};
use hexfleet_app::tiles::layer::{Visible, visible_tiles};
use hexfleet_app::tiles::{Background, TileStore};
use hexfleet_app::ui::map_view::CELL_ALPHA_OVER_TILES;
use hexfleet_app::ui::picture::{self, PictureInput};
use hexfleet_core::geo::{GeoFrame, LatLon};
use hexfleet_core::{Method, Plan, Scenario};
use web_time::Duration;

const W: u32 = 640;
const H: u32 = 480;

fn store(template: &str, cache: &std::path::Path) -> TileStore {
    let source = Background::custom(template, "test tiles").source().unwrap().unwrap();
    TileStore::new(source, Some(cache.to_owned()), Arc::new(|| {}))
}

struct Picture {
    plan: Plan,
    view: MapView,
    visible: Visible,
    image: image::RgbaImage,
}

/// The paper's 300 m plan over `store`'s tiles (after waiting for them).
fn picture(store: Option<&mut TileStore>) -> Picture {
    let plan = common::plan(&Scenario::paper(300.0, Method::Cluster));
    let grid = plan.scenario.prepare_with(plan.area.as_ref()).unwrap().grid;
    let size = DVec2::new(f64::from(W), f64::from(H));
    let view = MapView::fit_grid(&grid, size);
    let frame = GeoFrame::new(&plan.scenario.mission);
    let mut visible = Visible::default();
    let mut store = store;
    if let Some(store) = store.as_deref_mut() {
        visible = visible_tiles(&view, size, 1.0, &frame, store.source().max_zoom);
        assert!(store.wait_for(&visible.keys, Duration::from_mins(1)), "tiles did not come");
    }
    let gpu = common::gpu();
    let input = PictureInput {
        size: [W, H],
        view,
        scene: Arc::new(Scene::of_plan(&plan, &grid, 1)),
        mission: &plan.scenario.mission,
        legend: None,
        tiles: store,
    };
    let rgba = picture::render_rgba(&gpu.device, &gpu.queue, input).unwrap();
    Picture { plan, view, visible, image: image::RgbaImage::from_raw(W, H, rgba).unwrap() }
}

/// Fractional tile coordinates of `at` at zoom `z`: the slippy-map formulas,
/// written here again so the test does not lean on the code it checks.
fn mercator(at: LatLon, z: u8) -> DVec2 {
    let n = f64::from(1u32 << z);
    let lat = at.lat_deg.to_radians();
    DVec2::new(
        (at.lon_deg + 180.0) / 360.0 * n,
        (1.0 - (lat.tan() + 1.0 / lat.cos()).ln() / std::f64::consts::PI) / 2.0 * n,
    )
}

fn pixel(image: &image::RgbaImage, p: DVec2) -> [u8; 3] {
    let px = image.get_pixel(p.x.round() as u32, p.y.round() as u32).0;
    [px[0], px[1], px[2]]
}

fn close(a: [u8; 3], b: [u8; 3], tolerance: u8) -> bool {
    a.iter().zip(b).all(|(x, y)| x.abs_diff(y) <= tolerance)
}

/// Whether world point `p` lies outside every cell (the margin around the area).
fn grid_free(pic: &Picture, p: DVec2) -> bool {
    let grid = pic.plan.scenario.prepare_with(None).unwrap().grid;
    grid.locate(p).is_none() && grid.centres().iter().all(|c| c.distance(p) > grid.radius_m() + 2.0)
}

/// Screen pixel (from the top-left corner) of world point `p`.
fn screen(view: &MapView, p: DVec2) -> DVec2 {
    view.screen_from_world(p) + DVec2::new(f64::from(W), f64::from(H)) / 2.0
}

#[test]
fn the_tiles_under_known_places_are_the_right_ones_and_the_cells_line_up() {
    let server = TileServer::start();
    let cache = temp_dir("placement");
    let mut tiles = store(&server.template(), &cache);
    let pic = picture(Some(&mut tiles));
    let frame = GeoFrame::new(&pic.plan.scenario.mission);
    let z = pic.visible.zoom;
    assert_eq!(z, 17, "a 300 m area in 480 px is drawn with zoom-17 tiles");
    assert!(server.served() >= pic.visible.keys.len() && pic.visible.keys.len() >= 4, "{}", server.served());

    // The margins left and right of the area: the tile's own colour, at
    // every place whose tile the formulas above name.
    let mut checked = 0;
    for sx in (4..90).step_by(7).chain((W - 90..W - 4).step_by(7)) {
        for sy in (70..H - 60).step_by(9) {
            let p = DVec2::new(f64::from(sx), f64::from(sy));
            let world = pic.view.world_from_screen(p - DVec2::new(f64::from(W), f64::from(H)) / 2.0);
            let t = mercator(frame.to_wgs84(world), z);
            let inside = (t - t.floor()) * 256.0;
            if inside.min_element() < 3.0 || inside.max_element() > 253.0 {
                continue; // near a border: the border's own check below
            }
            let expect = tile_colour(z, t.x.floor() as u32, t.y.floor() as u32);
            assert!(
                close(pixel(&pic.image, p), expect, 3),
                "at {p}: {:?}, tile {t} is {expect:?}",
                pixel(&pic.image, p)
            );
            checked += 1;
        }
    }
    assert!(checked > 100, "{checked} places checked");

    // Tile borders where the formulas put them: along rows and columns of
    // the map, wherever the formulas step into the next tile the pixel (or
    // the one before it) is the dark border.
    let mut borders = 0;
    let lines = [100u32, 240, 380].map(|sy| (true, sy)).into_iter().chain([30u32, 60, 580, 610].map(|sx| (false, sx)));
    for (along_x, at) in lines {
        let mut last = None;
        for k in 4..(if along_x { W } else { H }) - 4 {
            let p =
                if along_x { DVec2::new(f64::from(k), f64::from(at)) } else { DVec2::new(f64::from(at), f64::from(k)) };
            let world = pic.view.world_from_screen(p - DVec2::new(f64::from(W), f64::from(H)) / 2.0);
            let tile = mercator(frame.to_wgs84(world), z).floor();
            if last.is_some_and(|l| l != tile) && grid_free(&pic, world) {
                let before = p - if along_x { DVec2::X } else { DVec2::Y };
                let (px, prev) = (pixel(&pic.image, p), pixel(&pic.image, before));
                assert!(close(px, BORDER, 30) || close(prev, BORDER, 30), "no border at {p}: {px:?} {prev:?}");
                borders += 1;
            }
            last = Some(tile);
        }
    }
    assert!(borders >= 6, "{borders} borders checked");

    // Cells: the UAV's colour at 60 % over the tile under the cell.
    let grid = pic.plan.scenario.prepare_with(None).unwrap().grid;
    let (mut matched, mut tried) = (0, 0);
    for cell in 0..grid.len() as u32 {
        let Some(uav) = pic.plan.owner[cell as usize] else { continue };
        if pic.plan.starts.contains(&cell) {
            continue;
        }
        let spot = grid.centre(cell) + DVec2::new(0.0, grid.radius_m() * 0.45);
        let t = mercator(frame.to_wgs84(spot), z);
        let inside = (t - t.floor()) * 256.0;
        if inside.min_element() < 6.0 || inside.max_element() > 250.0 {
            continue;
        }
        let tile = tile_colour(z, t.x.floor() as u32, t.y.floor() as u32);
        let cell_rgb = hexfleet_app::render::palette::uav_color(uav as usize);
        let expect: [u8; 3] = std::array::from_fn(|i| {
            (f32::from(cell_rgb[i]) * CELL_ALPHA_OVER_TILES + f32::from(tile[i]) * (1.0 - CELL_ALPHA_OVER_TILES))
                .round() as u8
        });
        tried += 1;
        matched += usize::from(close(pixel(&pic.image, screen(&pic.view, spot)), expect, 4));
    }
    // Tour lines cross some of the spots; all the others match.
    assert!(tried > 60 && matched * 10 >= tried * 8, "{matched} of {tried} cells over their tiles");
    egui_kittest::image_snapshot_options(&pic.image, "tiles_300m_loopback", &common::snapshot_options());
}

#[test]
fn a_second_start_without_the_server_shows_the_cached_tiles() {
    let cache = temp_dir("disk-cache");
    let (first, fetched) = {
        let server = TileServer::start();
        let mut tiles = store(&server.template(), &cache);
        let pic = picture(Some(&mut tiles));
        assert_eq!(tiles.stats().from_network, pic.visible.keys.len());
        (pic, server.template())
    }; // the server stops here: its port refuses from now on
    let mut tiles = store(&fetched, &cache);
    let second = picture(Some(&mut tiles));
    assert_eq!(tiles.stats().from_disk, second.visible.keys.len());
    assert_eq!((tiles.stats().from_network, tiles.stats().failed), (0, 0));
    assert!(tiles.unavailable().is_none());
    assert!(first.image == second.image, "the cached tiles draw the same picture");
}

#[test]
fn unreachable_tiles_leave_the_plan_drawn_with_a_quiet_notice() {
    let dead = {
        let server = TileServer::start();
        server.template()
    };
    let cache = temp_dir("unreachable");
    let mut tiles = store(&dead, &cache);
    let pic = picture(Some(&mut tiles));
    assert!(tiles.unavailable().is_some(), "the store says tiles are unavailable");
    assert_eq!(tiles.stats().from_network + tiles.stats().from_disk, 0);
    assert!(tiles.stats().failed >= 1);
    // The plan is drawn as without tiles: every pixel the same but where the
    // notice and the attribution sit (the bottom-right corner).
    let plain = picture(None);
    let differing: Vec<(u32, u32)> = pic
        .image
        .enumerate_pixels()
        .filter(|(x, y, p)| plain.image.get_pixel(*x, *y) != *p)
        .map(|(x, y, _)| (x, y))
        .collect();
    assert!(!differing.is_empty(), "the notice is drawn");
    assert!(
        differing.iter().all(|&(x, y)| x > W / 2 && y > H - 30),
        "{:?}",
        differing.iter().find(|&&(x, y)| x <= W / 2 || y <= H - 30)
    );
    for uav in 0..4 {
        let c = hexfleet_app::render::palette::uav_color(uav);
        assert!(pic.image.pixels().filter(|p| p.0 == c).count() > 1000, "UAV {uav} drawn");
    }
}

#[test]
fn render_writes_a_picture_without_a_window_and_refuses_bad_sizes() {
    let server = TileServer::start();
    let dir = temp_dir("render-cli");
    let plan = common::plan(&Scenario::paper(300.0, Method::Balanced));
    let plan_file = dir.join("plan.json");
    std::fs::write(&plan_file, plan.to_json()).unwrap();
    let out = dir.join("map.png");
    let run = |extra: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_hexfleet-app"))
            .arg("--render")
            .arg(&plan_file)
            .arg("--out")
            .arg(&out)
            .args(["--tiles", &server.template(), "--tile-cache"])
            .arg(dir.join("cache"))
            .args(extra)
            .output()
            .unwrap()
    };
    let done = run(&["--size", "800x500"]);
    assert!(done.status.success(), "{}", String::from_utf8_lossy(&done.stderr));
    let said = String::from_utf8_lossy(&done.stdout);
    assert!(said.contains("800×500") && said.contains("tiles at zoom"), "{said}");
    let image = image::open(&out).unwrap().to_rgba8();
    assert_eq!(image.dimensions(), (800, 500));
    assert!(server.served() > 0);
    // The tiles of the zoom it names show, in their exact colours.
    let zoom: u8 =
        said.split("tiles at zoom ").nth(1).unwrap().trim_end_matches(|c: char| !c.is_ascii_digit()).parse().unwrap();
    let colours: std::collections::HashSet<[u8; 3]> =
        (0..8).flat_map(|x| (0..8).map(move |y| tile_colour(zoom, x, y))).collect();
    let tile_pixels = image.pixels().filter(|p| colours.contains(&[p[0], p[1], p[2]])).count();
    assert!(tile_pixels > 20_000, "{tile_pixels} pixels of zoom-{zoom} tiles");

    let bad = run(&["--size", "0x500"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("between 1 and"), "{}", String::from_utf8_lossy(&bad.stderr));
    let missing = std::process::Command::new(env!("CARGO_BIN_EXE_hexfleet-app"))
        .args(["--render", "/nonexistent/plan.json", "--out"])
        .arg(dir.join("x.png"))
        .args(["--tiles", "off"])
        .output()
        .unwrap();
    assert_eq!(missing.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("/nonexistent/plan.json"));
    assert!(!dir.join("x.png").exists());
}

#[test]
fn a_server_that_never_answers_frees_its_slots_and_says_tiles_are_unavailable() {
    // A listener that accepts connections and never answers them.
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    let held = std::thread::spawn(move || {
        let mut open = Vec::new();
        for stream in listener.incoming().take(8) {
            open.push(stream);
        }
        std::thread::sleep(std::time::Duration::from_secs(5));
    });
    let cache = temp_dir("silent");
    let template = format!("http://127.0.0.1:{port}/{{z}}/{{x}}/{{y}}.png");
    let mut tiles = store(&template, &cache).with_timeout(Duration::from_millis(400));
    let keys: Vec<hexfleet_core::tiles::TileKey> =
        (0..6).map(|x| hexfleet_core::tiles::TileKey { z: 17, x: 66392 + x, y: 45093 }).collect();
    assert!(tiles.wait_for(&keys, Duration::from_mins(1)), "every tile settles (as failed)");
    assert_eq!(tiles.in_flight(), 0, "every slot is free again");
    // Given up on by the store ("no answer") or by the request's own time limit.
    let why = tiles.unavailable().unwrap();
    assert!(why.contains("no answer") || why.contains("timeout"), "{why}");
    assert_eq!(tiles.notices(), 1, "one notice for all of them");
    assert!(keys.iter().all(|&k| tiles.is_failed(k)));
    drop(held);
}
