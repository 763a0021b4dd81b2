//! A loopback XYZ tile server for the tests: `GET /{z}/{x}/{y}.png` answers
//! a 256-pixel tile of one colour that encodes its place ([`tile_colour`])
//! with a 2-pixel dark border, so placement is checkable from pixels. It
//! counts what it served and stops when dropped (the port then refuses).

use std::io::{BufRead as _, BufReader, Write as _};
use std::net::{TcpListener, TcpStream};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::thread::JoinHandle;

/// The border colour of every tile.
pub const BORDER: [u8; 3] = [40, 40, 40];
/// Border width, tile pixels.
pub const BORDER_PX: u32 = 2;

/// The colour of tile `z/x/y` (the browser test's tile server uses the same).
pub fn tile_colour(z: u8, x: u32, y: u32) -> [u8; 3] {
    [96 + (x % 8) as u8 * 20, 96 + (y % 8) as u8 * 20, 230u8.saturating_sub(z.saturating_mul(6))]
}

/// The PNG of tile `z/x/y`.
pub fn tile_png(z: u8, x: u32, y: u32) -> Vec<u8> {
    let fill = tile_colour(z, x, y);
    let image = image::RgbImage::from_fn(256, 256, |px, py| {
        let edge = px < BORDER_PX || py < BORDER_PX || px >= 256 - BORDER_PX || py >= 256 - BORDER_PX;
        image::Rgb(if edge { BORDER } else { fill })
    });
    let mut png = std::io::Cursor::new(Vec::new());
    image.write_to(&mut png, image::ImageFormat::Png).unwrap();
    png.into_inner()
}

/// A running server.
pub struct TileServer {
    port: u16,
    served: Arc<AtomicUsize>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

fn answer(mut stream: TcpStream, served: &AtomicUsize) {
    let mut line = String::new();
    if BufReader::new(&stream).read_line(&mut line).is_err() {
        return;
    }
    let path = line.split_whitespace().nth(1).unwrap_or("");
    let parts: Vec<&str> = path.trim_start_matches('/').trim_end_matches(".png").split('/').collect();
    let parsed = match parts.as_slice() {
        [z, x, y] => z.parse::<u8>().ok().zip(x.parse::<u32>().ok()).zip(y.parse::<u32>().ok()),
        _ => None,
    };
    let reply = match parsed {
        Some(((z, x), y)) => {
            served.fetch_add(1, Ordering::SeqCst);
            let body = tile_png(z, x, y);
            let mut r = format!(
                "HTTP/1.1 200 OK\r\nContent-Type: image/png\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
                body.len()
            )
            .into_bytes();
            r.extend_from_slice(&body);
            r
        }
        None => b"HTTP/1.1 404 Not Found\r\nContent-Length: 0\r\nConnection: close\r\n\r\n".to_vec(),
    };
    drop(stream.write_all(&reply));
}

impl TileServer {
    /// Starts a server on a free loopback port.
    pub fn start() -> TileServer {
        let listener = TcpListener::bind("127.0.0.1:0").unwrap();
        let port = listener.local_addr().unwrap().port();
        let served = Arc::new(AtomicUsize::new(0));
        let stop = Arc::new(AtomicBool::new(false));
        let (served2, stop2) = (Arc::clone(&served), Arc::clone(&stop));
        let thread = std::thread::spawn(move || {
            for stream in listener.incoming() {
                if stop2.load(Ordering::SeqCst) {
                    break;
                }
                if let Ok(stream) = stream {
                    let served = Arc::clone(&served2);
                    std::thread::spawn(move || answer(stream, &served));
                }
            }
        });
        TileServer { port, served, stop, thread: Some(thread) }
    }

    /// The URL template of this server's tiles.
    pub fn template(&self) -> String {
        format!("http://127.0.0.1:{}/{{z}}/{{x}}/{{y}}.png", self.port)
    }

    /// Tiles served so far.
    pub fn served(&self) -> usize {
        self.served.load(Ordering::SeqCst)
    }
}

impl Drop for TileServer {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        drop(TcpStream::connect(("127.0.0.1", self.port)));
        if let Some(thread) = self.thread.take() {
            drop(thread.join());
        }
    }
}

/// A fresh empty folder under the target's temporary folder.
pub fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("hexfleet-test-{name}-{}", std::process::id()));
    drop(std::fs::remove_dir_all(&dir));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
