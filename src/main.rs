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
fn main() {}
