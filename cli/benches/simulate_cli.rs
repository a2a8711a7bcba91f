//! The command line end to end on the paper's case (6 m at 0.2 mm, 30,000
//! points, 2 modes, 50,000 passes: 3e9 mode-steps), for comparison with the
//! library's `fast_paper_case_50000_passes` (`cargo bench --bench simulate`
//! at the root): what reading, writing and the process add.

#[path = "../../benches/paper_case.rs"]
mod paper_case;
use divan::counter::ItemsCount;
use paper_case::{DX, inputs};

/// The command line end to end on the paper's case: reading a 30,000-point
/// profile CSV and a 50,000-line speed file, simulating, writing the CSV.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn cli_end_to_end_50000_passes(bencher: divan::Bencher) {
    let (m, z, speeds) = inputs(50_000);
    let dir = std::env::temp_dir().join(format!("corrugation-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let model = dir.join("m.toml");
    std::fs::write(&model, m.to_toml_string()).unwrap();
    let mut p = String::from("x,z\n");
    for (j, v) in z.iter().enumerate() {
        p.push_str(&format!("{:?},{:?}\n", j as f64 * DX, v));
    }
    std::fs::write(dir.join("p.csv"), p).unwrap();
    let s: String = speeds.iter().map(|a| format!("{a:?}\n")).collect();
    std::fs::write(dir.join("s.txt"), s).unwrap();
    let steps = (z.len() * speeds.len() * m.modes().len()) as u64;
    bencher.counter(ItemsCount::new(steps)).bench(|| {
        let st = std::process::Command::new(env!("CARGO_BIN_EXE_corrugation"))
            .args(["simulate", "--model"])
            .arg(&model)
            .arg("--profile-csv")
            .arg(dir.join("p.csv"))
            .arg("--speeds-file")
            .arg(dir.join("s.txt"))
            .arg("--out")
            .arg(dir.join("out.csv"))
            .status()
            .unwrap();
        assert!(st.success());
    });
    let _ = std::fs::remove_dir_all(&dir);
}

fn main() {
    divan::main();
}
