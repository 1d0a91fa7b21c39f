//! Measures the simulator on a scene file: `cargo run --release -p srem-sim --example bench_sim --
//! scenes/default.scene.json o1 0.5 0.0` prints `bench_sim`'s figures as JSON.

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [path, pick, x, y] = args.as_slice() else {
        eprintln!("usage: bench_sim SCENE.json OBJECT_ID X_M Y_M");
        return ExitCode::from(2);
    };
    let (Ok(x), Ok(y)) = (x.parse::<f64>(), y.parse::<f64>()) else {
        eprintln!("X_M and Y_M must be numbers");
        return ExitCode::from(2);
    };
    let scene = match std::fs::read_to_string(path)
        .map_err(|e| e.to_string())
        .and_then(|t| srem_plan::Scene::from_json(&t).map_err(|e| e.to_string()))
    {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{path}: {e}");
            return ExitCode::from(2);
        }
    };
    match srem_sim::bench_sim(&scene, pick, [x, y], 2400) {
        Ok(b) => {
            println!("{}", serde_json::to_string_pretty(&b).unwrap_or_default());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}
