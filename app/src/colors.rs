//! Display colours of objects in recordings: the scene's `rgb`, or a colour for its colour word.

use re_sdk_types::components::Color;
use srem_plan::Object;

/// The object's display colour.
pub(crate) fn color_of(object: &Object) -> Color {
    let [r, g, b] = object.rgb.unwrap_or_else(|| named_rgb(&object.color));
    Color::from_rgb(r, g, b)
}

/// A display colour for a colour word without an `rgb` (grey for words it does not know).
fn named_rgb(name: &str) -> [u8; 3] {
    match name.to_ascii_lowercase().as_str() {
        "red" => [255, 87, 89],
        "green" => [89, 169, 79],
        "blue" => [78, 121, 167],
        "yellow" => [237, 201, 72],
        "orange" => [242, 142, 43],
        "purple" => [176, 122, 161],
        "pink" => [255, 157, 167],
        "brown" => [156, 117, 95],
        "cyan" => [118, 183, 178],
        "white" => [240, 240, 240],
        "black" => [40, 40, 40],
        _ => [170, 170, 170],
    }
}
