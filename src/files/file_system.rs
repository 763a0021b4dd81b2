//! The browser's File System Access API (`showSaveFilePicker`, a file
//! handle's `createWritable`), where the browser has it: the page writes the
//! file the user picked, and the browser swaps the new contents in when the
//! stream closes (never a half-written file). Called through `js_sys`
//! reflection, as `web-sys` has these only behind its unstable flag.

use js_sys::{Array, Function, Object, Promise, Reflect};
use wasm_bindgen::{JsCast as _, JsValue};
use wasm_bindgen_futures::JsFuture;

/// The page's `showSaveFilePicker`, if the browser has one.
pub(super) fn save_picker() -> Option<Function> {
    let window = web_sys::window()?;
    Reflect::get(&window, &JsValue::from_str("showSaveFilePicker")).ok()?.dyn_into::<Function>().ok()
}

/// A JavaScript error's name and message.
fn describe(err: &JsValue) -> String {
    let field = |name: &str| Reflect::get(err, &JsValue::from_str(name)).ok().and_then(|v| v.as_string());
    match (field("name"), field("message")) {
        (Some(name), Some(message)) => format!("{name}: {message}"),
        (_, Some(message)) => message,
        _ => format!("{err:?}"),
    }
}

/// Sets `object[key] = value`.
fn set(object: &Object, key: &str, value: &JsValue) {
    // Setting a field of a fresh plain object cannot fail.
    let _ = Reflect::set(object, &JsValue::from_str(key), value);
}

/// Calls `target[method](...args)` and waits for the promise it returns.
async fn call(target: &JsValue, method: &str, args: &[JsValue]) -> Result<JsValue, String> {
    let function = Reflect::get(target, &JsValue::from_str(method))
        .ok()
        .and_then(|f| f.dyn_into::<Function>().ok())
        .ok_or_else(|| format!("the browser has no {method}"))?;
    let returned = function.apply(target, &args.iter().collect::<Array>()).map_err(|e| describe(&e))?;
    JsFuture::from(Promise::resolve(&returned)).await.map_err(|e| describe(&e))
}

/// Asks the user for a plan file to save to, suggesting `suggested`: its
/// handle, or `None` if the user cancelled.
pub(super) async fn pick(picker: &Function, suggested: &str) -> Result<Option<JsValue>, String> {
    let accept = Object::new();
    set(&accept, "application/json", &Array::of1(&JsValue::from_str(".json")));
    let kind = Object::new();
    set(&kind, "description", &JsValue::from_str("hexfleet plan"));
    set(&kind, "accept", &accept);
    let options = Object::new();
    set(&options, "suggestedName", &JsValue::from_str(suggested));
    set(&options, "types", &Array::of1(&kind));
    let window = web_sys::window().map_or(JsValue::UNDEFINED, JsValue::from);
    let returned = picker.call1(&window, &options).map_err(|e| describe(&e))?;
    match JsFuture::from(Promise::resolve(&returned)).await {
        Ok(handle) => Ok(Some(handle)),
        Err(err)
            if Reflect::get(&err, &JsValue::from_str("name")).ok().and_then(|n| n.as_string()).as_deref()
                == Some("AbortError") =>
        {
            Ok(None)
        }
        Err(err) => Err(describe(&err)),
    }
}

/// Writes `text` into the file of `handle`, whole: the file's name.
pub(super) async fn write(handle: &JsValue, text: &str) -> Result<String, String> {
    let stream = call(handle, "createWritable", &[]).await?;
    let written = match call(&stream, "write", &[JsValue::from_str(text)]).await {
        Ok(_) => call(&stream, "close", &[]).await,
        Err(err) => Err(err),
    };
    if let Err(err) = written {
        // Drop the half-written copy (the file keeps its old contents) and its lock.
        let _ = call(&stream, "abort", &[]).await;
        return Err(err);
    }
    Ok(Reflect::get(handle, &JsValue::from_str("name"))
        .ok()
        .and_then(|n| n.as_string())
        .unwrap_or_else(|| "the file".into()))
}
