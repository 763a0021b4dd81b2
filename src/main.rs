//! Entry points of the hexfleet planner: native and web.
//!
//! Natively, `hexfleet-app [PLAN.json]` opens the planner, on the given plan
//! file if there is one.

#[cfg(not(target_arch = "wasm32"))]
fn main() -> eframe::Result {
    let plan_path = std::env::args_os().nth(1).map(std::path::PathBuf::from);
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
            let mut app = hexfleet_app::HexfleetApp::new(cc);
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
    wasm_bindgen_futures::spawn_local(async {
        let Some(document) = eframe::web_sys::window().and_then(|w| w.document()) else { return };
        let Some(canvas) = document
            .get_element_by_id("the_canvas_id")
            .and_then(|e| e.dyn_into::<eframe::web_sys::HtmlCanvasElement>().ok())
        else {
            log::error!("no <canvas id=\"the_canvas_id\"> in the page");
            return;
        };
        let started = eframe::WebRunner::new()
            .start(
                canvas,
                eframe::WebOptions::default(),
                Box::new(|cc| Ok(Box::new(hexfleet_app::HexfleetApp::new(cc)))),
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
