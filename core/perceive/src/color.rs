//! Colour words: nearest palette colour in CIELAB (D65, sRGB), measured RGB kept beside the word.
//!
//! Shade is allowed for: a surface turned from the light returns the same colour darker, i.e. the
//! palette colour scaled in linear RGB. Each entry is compared at its best scale in [0.3, 1.1],
//! paying `SHADE_COST` ΔE per unit of |ln scale|, so a shaded brown is still brown and not black,
//! while a lit gray is still gray and not a shaded white.
//!
//! The default palette holds the benchmark's colours (Ravens' `TRAIN_COLORS` ∪ `EVAL_COLORS`, as
//! `srem-plan`'s catalogue draws them) and the page's display colours for the same words
//! (`web/colors.js`), so objects drawn either way get their word back.

/// ΔE charged per unit of |ln scale| when a palette colour is darkened (or brightened) to match.
const SHADE_COST: f64 = 5.0;
/// The scales tried: 0.3 to 1.1, evenly in ln.
const N_SCALES: usize = 24;
const SCALE_RANGE: [f64; 2] = [0.3, 1.1];

/// One colour word and a display colour it names.
#[derive(Debug, Clone, PartialEq)]
pub struct PaletteEntry {
    /// The word, such as `red`.
    pub word: String,
    /// An sRGB colour it names, 0–255 per channel.
    pub rgb: [u8; 3],
}

/// The colours perception can name; a word may appear with several display colours.
#[derive(Debug, Clone, PartialEq)]
pub struct Palette {
    entries: Vec<(PaletteEntry, Vec<Shade>)>,
}

/// A palette colour at one scale: its CIELAB colour and the cost of that scale.
type Shade = ([f64; 3], f64);

/// The benchmark's colours (catalogue) first, then the page's display colours of the same words.
const PROJECT_COLORS: &[(&str, [u8; 3])] = &[
    ("blue", [78, 121, 167]),
    ("red", [255, 87, 89]),
    ("green", [89, 169, 79]),
    ("yellow", [237, 201, 72]),
    ("brown", [156, 117, 95]),
    ("gray", [186, 176, 172]),
    ("cyan", [118, 183, 178]),
    ("orange", [242, 142, 43]),
    ("purple", [176, 122, 161]),
    ("pink", [255, 157, 167]),
    ("white", [255, 255, 255]),
    ("red", [220, 50, 47]),
    ("green", [60, 170, 70]),
    ("blue", [45, 110, 220]),
    ("yellow", [235, 200, 40]),
    ("orange", [245, 140, 30]),
    ("purple", [140, 80, 190]),
    ("pink", [240, 130, 180]),
    ("brown", [140, 90, 50]),
    ("gray", [140, 140, 140]),
    ("white", [240, 240, 240]),
    ("black", [40, 40, 40]),
    ("cyan", [40, 190, 200]),
];

impl Default for Palette {
    /// The project's colour words (see the file's header).
    fn default() -> Self {
        Palette::new(PROJECT_COLORS.iter().map(|(word, rgb)| PaletteEntry {
            word: (*word).to_string(),
            rgb: *rgb,
        }))
    }
}

impl Palette {
    /// A palette of these entries.
    pub fn new(entries: impl IntoIterator<Item = PaletteEntry>) -> Palette {
        Palette {
            entries: entries
                .into_iter()
                .map(|e| {
                    let linear = e.rgb.map(linear_from_srgb);
                    let shades = (0..N_SCALES)
                        .map(|k| {
                            let t = k as f64 / (N_SCALES - 1) as f64;
                            let ln_s = SCALE_RANGE[0].ln() + t * (SCALE_RANGE[1].ln() - SCALE_RANGE[0].ln());
                            let s = ln_s.exp();
                            (
                                lab_from_linear(linear.map(|c| (c * s).min(1.0))),
                                SHADE_COST * ln_s.abs(),
                            )
                        })
                        .collect();
                    (e, shades)
                })
                .collect(),
        }
    }

    /// The colour of `word` (its first entry), case-insensitive.
    pub fn rgb_of(&self, word: &str) -> Option<[u8; 3]> {
        self.entries
            .iter()
            .find(|(e, _)| e.word.eq_ignore_ascii_case(word.trim()))
            .map(|(e, _)| e.rgb)
    }

    /// Whether the palette names no colour.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The word of the entry nearest to `rgb` in CIELAB (ΔE*ab, shade allowed for as the file's
    /// header says); `None` for an empty palette.
    pub fn nearest_word(&self, rgb: [u8; 3]) -> Option<&str> {
        let lab = lab_from_rgb(rgb);
        let cost = |shades: &[Shade]| {
            shades
                .iter()
                .map(|(l, penalty)| distance_sq(l, &lab).sqrt() + penalty)
                .fold(f64::INFINITY, f64::min)
        };
        self.entries
            .iter()
            .map(|(e, shades)| (e, cost(shades)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(e, _)| e.word.as_str())
    }
}

fn distance_sq(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)
}

fn linear_from_srgb(c: u8) -> f64 {
    let c = f64::from(c) / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// CIELAB `[L*, a*, b*]` of an sRGB colour (D65 white).
pub(crate) fn lab_from_rgb(rgb: [u8; 3]) -> [f64; 3] {
    lab_from_linear(rgb.map(linear_from_srgb))
}

/// CIELAB of a linear-RGB colour (each channel 0–1).
fn lab_from_linear(lin: [f64; 3]) -> [f64; 3] {
    let x = (0.4124564 * lin[0] + 0.3575761 * lin[1] + 0.1804375 * lin[2]) / 0.95047;
    let y = 0.2126729 * lin[0] + 0.7151522 * lin[1] + 0.0721750 * lin[2];
    let z = (0.0193339 * lin[0] + 0.1191920 * lin[1] + 0.9503041 * lin[2]) / 1.08883;
    let f = |t: f64| {
        if t > 216.0 / 24389.0 {
            t.cbrt()
        } else {
            (24389.0 / 27.0 * t + 16.0) / 116.0
        }
    };
    let (fx, fy, fz) = (f(x), f(y), f(z));
    [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn white_and_black_sit_at_the_ends_of_lightness() {
        let white = lab_from_rgb([255, 255, 255]);
        assert!(
            (white[0] - 100.0).abs() < 1e-3 && white[1].abs() < 1e-3 && white[2].abs() < 1e-3,
            "{white:?}"
        );
        let black = lab_from_rgb([0, 0, 0]);
        assert!(black[0].abs() < 1e-9);
    }

    #[test]
    fn every_palette_colour_names_itself_and_shading_keeps_the_word() {
        let palette = Palette::default();
        for (word, rgb) in PROJECT_COLORS {
            assert_eq!(palette.nearest_word(*rgb), Some(*word), "{rgb:?}");
        }
        // A benchmark red a little darker and noisier is still red.
        assert_eq!(palette.nearest_word([230, 80, 85]), Some("red"));
        // The benchmark's brown on a slope turned from the light (0.6 of its sRGB) is brown, not black.
        assert_eq!(palette.nearest_word([94, 70, 57]), Some("brown"));
        // The benchmark's gray lit is gray, and white in light shade is white.
        assert_eq!(palette.nearest_word([188, 175, 170]), Some("gray"));
        assert_eq!(palette.nearest_word([228, 229, 227]), Some("white"));
        assert_eq!(Palette::new([]).nearest_word([1, 2, 3]), None);
    }
}
