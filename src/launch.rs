//! The desktop app's command line:
//!
//! ```text
//! hexfleet-app [PLAN.json] [--dem FILE] [--tiles osm|off|URL] [--tile-cache DIR]
//! hexfleet-app --render PLAN.json --out MAP.png [--size WxH] [--tiles osm|off|URL]
//!              [--tile-cache DIR] [--north-up] [--no-legend]
//! ```

use std::path::PathBuf;

use crate::app::Startup;
use crate::headless::RenderJob;
use crate::tiles::{Background, BackgroundKind};

/// The usage text.
pub const USAGE: &str = "usage: hexfleet-app [PLAN.json] [--dem FILE] [--tiles osm|off|URL] [--tile-cache DIR]
       hexfleet-app --render PLAN.json --out MAP.png [--size WxH] [--tiles osm|off|URL]
                    [--tile-cache DIR] [--north-up] [--no-legend]
  --tiles       the map background: OpenStreetMap (osm), none (off), or a tile URL
                template with {z}, {x} and {y}, e.g. http://localhost:8080/{z}/{x}/{y}.png
  --tile-cache  where tiles are cached on disk (default: the platform's cache folder)
  --dem         an elevation model (GeoTIFF or SRTM .hgt) to fly the plans over
  --render      write a picture of the plan file to --out and exit, without a window
  --size        the picture's width and height in pixels (default 1920x1080)";

/// What the command line asks for.
#[derive(Debug, Clone, PartialEq)]
pub enum Launch {
    /// Open the app (on this plan file, if any).
    App {
        /// The plan file to open.
        plan: Option<PathBuf>,
        /// The background, if given.
        background: Option<Background>,
        /// The tile cache, if given.
        tile_cache_dir: Option<PathBuf>,
        /// The elevation model to open first, if given.
        dem: Option<PathBuf>,
    },
    /// Render a picture and exit.
    Render(RenderJob),
    /// Print the usage.
    Help,
}

impl Launch {
    /// The app's start options of an `App` launch.
    pub fn startup(background: Option<Background>, tile_cache_dir: Option<PathBuf>) -> Startup {
        Startup { background, tile_cache_dir }
    }
}

/// `--tiles VALUE` as a background.
pub fn parse_background(value: &str) -> Result<Background, String> {
    let background = match value {
        "osm" | "map" => Background { kind: BackgroundKind::Map, ..Background::default() },
        "off" | "none" => Background::off(),
        url => Background::custom(url, ""),
    };
    background.source().map_err(|e| format!("--tiles: {e}"))?;
    Ok(background)
}

/// `WxH` as a size.
pub fn parse_size(value: &str) -> Result<[u32; 2], String> {
    let bad = || format!("--size {value:?}: give width x height in pixels, e.g. 1920x1080");
    let (w, h) = value.split_once(['x', 'X', '×']).ok_or_else(bad)?;
    let size = [w.trim().parse().map_err(|_| bad())?, h.trim().parse().map_err(|_| bad())?];
    crate::ui::picture::check_size(size).map_err(|e| e.to_string())?;
    Ok(size)
}

/// Parses the arguments after the program's name.
pub fn parse(args: &[String]) -> Result<Launch, String> {
    let mut plan = None;
    let mut render = None;
    let mut out = None;
    let mut size = [1920, 1080];
    let mut size_given = false;
    let mut background = None;
    let mut tile_cache_dir = None;
    let mut north_up = false;
    let mut legend = true;
    let mut dem = None;
    let mut it = args.iter();
    while let Some(arg) = it.next() {
        let mut value = |name: &str| it.next().cloned().ok_or_else(|| format!("{name} needs a value\n{USAGE}"));
        match arg.as_str() {
            "-h" | "--help" => return Ok(Launch::Help),
            "--render" => render = Some(PathBuf::from(value("--render")?)),
            "--out" => out = Some(PathBuf::from(value("--out")?)),
            "--size" => {
                size = parse_size(&value("--size")?)?;
                size_given = true;
            }
            "--tiles" => background = Some(parse_background(&value("--tiles")?)?),
            "--tile-cache" => tile_cache_dir = Some(PathBuf::from(value("--tile-cache")?)),
            "--north-up" => north_up = true,
            "--no-legend" => legend = false,
            "--dem" => dem = Some(PathBuf::from(value("--dem")?)),
            flag if flag.starts_with('-') => return Err(format!("unknown option {flag}\n{USAGE}")),
            path if plan.is_none() => plan = Some(PathBuf::from(path)),
            extra => return Err(format!("one plan file at most ({extra:?} is a second)\n{USAGE}")),
        }
    }
    match render {
        Some(_) if dem.is_some() => Err(format!("--dem goes with the app, not --render\n{USAGE}")),
        Some(plan_file) => {
            if plan.is_some() {
                return Err(format!("--render takes the plan file itself\n{USAGE}"));
            }
            let out = out.ok_or_else(|| format!("--render needs --out MAP.png\n{USAGE}"))?;
            Ok(Launch::Render(RenderJob {
                plan: plan_file,
                out,
                size,
                background: background.unwrap_or_default(),
                tile_cache_dir: tile_cache_dir.or_else(crate::tiles::default_cache_dir),
                north_up,
                legend,
            }))
        }
        None if out.is_some() || size_given || north_up || !legend => {
            Err(format!("--out, --size, --north-up and --no-legend go with --render\n{USAGE}"))
        }
        None => Ok(Launch::App { plan, background, tile_cache_dir, dem }),
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;

    fn args(s: &str) -> Vec<String> {
        s.split_whitespace().map(str::to_owned).collect()
    }

    #[test]
    fn the_app_and_render_command_lines_parse() {
        assert_eq!(parse(&[]).unwrap(), Launch::App { plan: None, background: None, tile_cache_dir: None, dem: None });
        let Launch::App { dem, .. } = parse(&args("p.json --dem hill.tif")).unwrap() else { panic!() };
        assert_eq!(dem, Some(PathBuf::from("hill.tif")));
        let Launch::App { plan, background, .. } = parse(&args("p.json --tiles off")).unwrap() else { panic!() };
        assert_eq!((plan.unwrap(), background.unwrap()), (PathBuf::from("p.json"), Background::off()));
        let Launch::Render(job) = parse(&args(
            "--render p.json --out m.png --size 640x480 --tiles http://127.0.0.1:1/{z}/{x}/{y}.png --north-up",
        ))
        .unwrap() else {
            panic!()
        };
        assert_eq!((job.size, job.north_up, job.legend), ([640, 480], true, true));
        assert_eq!(job.background.kind, BackgroundKind::Custom);
    }

    #[test]
    fn bad_command_lines_say_what_is_wrong() {
        for (line, expect) in [
            ("--render p.json", "needs --out"),
            ("--render p.json --out m.png --size 0x10", "between 1 and"),
            ("--render p.json --out m.png --size big", "width x height"),
            ("--tiles http://x/{z}.png", "lacks {x} and {y}"),
            ("--out m.png", "go with --render"),
            ("--size 10x10", "go with --render"),
            ("--frobnicate", "unknown option"),
            ("a.json b.json", "one plan file"),
            ("--tiles", "needs a value"),
        ] {
            let err = parse(&args(line)).unwrap_err();
            assert!(err.contains(expect), "{line}: {err}");
        }
    }
}
