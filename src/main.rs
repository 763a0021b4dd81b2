//! Entry points of the hexfleet planner: native and web.
//!
//! Natively, `hexfleet-app [PLAN.json]` opens the planner, on the given plan
//! file if there is one; `hexfleet-app --render PLAN.json --out MAP.png`
//! writes a picture of a plan without a window (see [`hexfleet_app::launch`]).

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    use hexfleet_app::launch::{self, Launch};
    use std::process::ExitCode;

    let args: Vec<String> = std::env::args().skip(1).collect();
    match launch::parse(&args) {
        Err(err) => {
            eprintln!("hexfleet-app: {err}");
            ExitCode::from(2)
        }
        Ok(Launch::Help) => {
            println!("{}", launch::USAGE);
            ExitCode::SUCCESS
        }
        Ok(Launch::Render(job)) => match hexfleet_app::headless::render(&job) {
            Ok(done) => {
                println!("{done}");
                ExitCode::SUCCESS
            }
            Err(err) => {
                eprintln!("hexfleet-app: {err}");
                ExitCode::FAILURE
            }
        },
        Ok(Launch::App { plan, background, tile_cache_dir, dem }) => {
            match run_app(plan, dem, Launch::startup(background, tile_cache_dir)) {
                Ok(()) => ExitCode::SUCCESS,
                Err(err) => {
                    eprintln!("hexfleet-app: {err}");
                    ExitCode::FAILURE
                }
            }
        }
    }
}

#[cfg(not(target_arch = "wasm32"))]
fn run_app(
    plan_path: Option<std::path::PathBuf>,
    dem: Option<std::path::PathBuf>,
    startup: hexfleet_app::app::Startup,
) -> eframe::Result {
    let options = eframe::NativeOptions {
        renderer: eframe::Renderer::Wgpu,
        viewport: egui::ViewportBuilder::default()
            .with_title("hexfleet — UAV area monitoring planner")
            .with_inner_size([1280.0, 800.0])
            .with_min_inner_size([900.0, 560.0])
            .with_position([0.0, 0.0]),
        ..Default::default()
    };
    eframe::run_native(
        "hexfleet",
        options,
        Box::new(move |cc| {
            let mut app = hexfleet_app::HexfleetApp::with_startup(cc, startup);
            // The model first: an opened plan's altitudes are checked against it.
            if let Some(path) = &dem {
                app.open_elevation_path(path);
            }
            if let Some(path) = &plan_path {
                app.open_path(path);
            }
            Ok(Box::new(app))
        }),
    )
}

#[cfg(target_arch = "wasm32")]
fn main() {
    use eframe::wasm_bindgen::JsCast as _;

    eframe::WebLogger::init(log::LevelFilter::Info).ok();
    // The same bundle is the page's planning worker (web/worker.js).
    if hexfleet_app::worker::scope::in_worker() {
        hexfleet_app::worker::scope::serve();
        return;
    }
    wasm_bindgen_futures::spawn_local(async {
        let Some(document) = eframe::web_sys::window().and_then(|w| w.document()) else { return };
        let Some(canvas) = document
            .get_element_by_id("the_canvas_id")
            .and_then(|e| e.dyn_into::<eframe::web_sys::HtmlCanvasElement>().ok())
        else {
            log::error!("no <canvas id=\"the_canvas_id\"> in the page");
            return;
        };
        // `?tiles=osm|off|TEMPLATE` picks the map background (for local tile servers and tests).
        let search = eframe::web_sys::window().and_then(|w| w.location().search().ok()).unwrap_or_default();
        let startup = hexfleet_app::app::Startup {
            background: hexfleet_app::tiles::background_from_query(&search),
            tile_cache_dir: None,
        };
        let started = eframe::WebRunner::new()
            .start(
                canvas,
                eframe::WebOptions::default(),
                Box::new(move |cc| Ok(Box::new(hexfleet_app::HexfleetApp::with_startup(cc, startup)))),
            )
            .await;
        if let Some(loading) = document.get_element_by_id("loading_text") {
            match started {
                Ok(()) => loading.remove(),
                Err(err) => {
                    loading
                        .set_inner_html("<p>The planner could not start. See the developer console for details.</p>");
                    log::error!("failed to start: {err:?}");
                }
            }
        }
    });
}
