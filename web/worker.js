// The page's planning worker: a second instance of the same bundle. Its
// `main` sees that it runs in a worker and serves the page's commands
// (src/worker/scope.rs) instead of starting the map.
import init from "./pkg/hexfleet-app.js";

init().catch((err) => {
  // The page's error handler shows this and falls back to planning in frames.
  setTimeout(() => { throw err; });
});
