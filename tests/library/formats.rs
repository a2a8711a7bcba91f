//! The input file formats (`corrugation::formats`, docs/formats.md): every
//! accepted form of each grammar, every refusal with its line (and column),
//! and property tests that no input makes a parser panic.

use corrugation::formats::{
    MAX_PROFILE_HEIGHT, MAX_ROUGHNESS_RANGE, MIN_ROUGHNESS_RANGE, SpeedUnit, parse_limit_spectrum,
    parse_profile, parse_roughness_profile, parse_speed_log, parse_speed_ratios,
    parse_third_octave_spectrum,
};
use corrugation::physical::PhysicalParameters;
use corrugation::{Error, ModalModel};

/// The error's line, and its message, which must contain every needle.
fn refused<T: std::fmt::Debug>(r: corrugation::Result<T>, needles: &[&str]) -> Option<usize> {
    let e = r.unwrap_err();
    let msg = e.to_string();
    for n in needles {
        assert!(msg.contains(n), "{msg:?} lacks {n:?}");
    }
    e.line()
}

mod speed_ratios {
    use super::*;

    #[test]
    fn accepted_forms() {
        let want = vec![1.0, 0.95, 1.05];
        for text in [
            "1\n0.95\n1.05\n",
            "1\n0.95\n1.05",
            "1\n0.95\n1.05\n\n  \n",
            "# header comment\n1\n  # indented comment\n0.95\n1.05\n# end\n",
            "1\r\n0.95\r\n1.05\r\n",
            "1\r0.95\r1.05\r",
            "\u{feff}1\n0.95\n1.05\n",
            "  1  \n\t0.95\n1.05\n",
            "+1\n.95\n1.05e0\n",
            "1.\n9.5E-1\n105e-2\n",
        ] {
            assert_eq!(parse_speed_ratios(text).unwrap(), want, "{text:?}");
        }
        // Blank lines after the last ratio, even before a final comment.
        assert_eq!(parse_speed_ratios("1\n\n# end\n").unwrap(), vec![1.0]);
    }

    #[test]
    fn refusals_name_the_line() {
        for (text, line, needle) in [
            ("1\n\n2\n", 2, "empty line"),
            ("\n1\n", 1, "empty line"),
            ("1\nfast\n", 2, "\"fast\" is not a number"),
            ("1\n0\n", 2, "\"0\": must be a finite number > 0"),
            ("1\n1\n-0.5\n", 3, "\"-0.5\""),
            ("nan\n", 1, "\"nan\""),
            ("inf\n", 1, "finite"),
            ("1 # fast pass\n", 1, "not a number"),
            ("1,2\n", 1, "not a number"),
            ("speed_ratio\n1\n", 1, "not a number"),
        ] {
            let at = format!("speed-ratio file line {line}: ");
            assert_eq!(
                refused(parse_speed_ratios(text), &[&at, needle]),
                Some(line),
                "{text:?}"
            );
        }
        for text in ["", "\n\n", "# only a comment\n"] {
            let e = parse_speed_ratios(text).unwrap_err();
            assert!(matches!(e, Error::Parse { .. }), "{e:?}");
            let msg = e.to_string();
            assert!(
                msg.contains("empty") && msg.contains("no speed ratios"),
                "{msg}"
            );
        }
    }
}

mod speed_log {
    use super::*;

    #[test]
    fn accepted_forms() {
        let kmh = vec![20.0, 25.0];
        for (text, unit) in [
            ("pass,speed_kmh\n1,72\n2,90\n", None),
            ("pass,speed_kmh\n1,72\n2,90\n", Some(SpeedUnit::Kmh)),
            ("# site 1\n\npass,Speed_KMH\n1,72\n\n2,90\n# end\n", None),
            ("speed\n72\n90\n", None),
            ("speed\n72\n90\n", Some(SpeedUnit::Kmh)),
            ("speed\n20\n25\n", Some(SpeedUnit::Ms)),
            ("speed_ms\n20\n25\n", None),
            ("SPEED_M_S\n20\n25\n", Some(SpeedUnit::Ms)),
            // The first speed column wins.
            ("speed_kmh,speed_ms\n72,1\n90,1\n", None),
            // An empty speed cell is a pass without a recorded speed.
            ("t,speed_kmh\na,72\nb,\nc,90\n", None),
            ("\"t\",\"speed_kmh\"\n\"a, b\",\"72\"\nc, 90 \n", None),
            ("  speed_kmh  \n 72 \n\t90\n", None),
            ("  # indented comment\nspeed_kmh\n72\n90\n", None),
            ("72\n90\n", Some(SpeedUnit::Kmh)),
            ("# km/h\n72\n\n  # more\n90\n", Some(SpeedUnit::Kmh)),
            ("20\n25\n", Some(SpeedUnit::Ms)),
            ("+72\n9e1\n", Some(SpeedUnit::Kmh)),
            ("\u{feff}speed_kmh\r\n72\r\n90\r\n", None),
        ] {
            assert_eq!(parse_speed_log(text, unit).unwrap(), kmh, "{text:?}");
        }
    }

    #[test]
    fn refusals_name_the_line_and_column() {
        for (text, unit, line, needles) in [
            (
                "speed_kmh\n72\n-3\n",
                None,
                Some(3),
                &[
                    "speed log line 3, column 1: speed_kmh = -3: a pass speed must be a finite number > 0",
                ][..],
            ),
            (
                "t,speed_kmh\na,72\nb,fast\n",
                None,
                Some(3),
                &["column 2", "\"fast\" is not a number"],
            ),
            ("speed_kmh\n72\nnan\n", None, Some(3), &["finite"]),
            (
                "velocity\n72\n",
                None,
                Some(1),
                &[
                    "no column named speed, speed_kmh or speed_ms",
                    "\"velocity\"",
                ],
            ),
            (
                "# c\nspeed_kmh\n72\n90\n",
                Some(SpeedUnit::Ms),
                Some(2),
                &[
                    "column 1",
                    "the speed unit ms contradicts the column speed_kmh",
                ],
            ),
            (
                "speed_ms\n20\n25\n",
                Some(SpeedUnit::Kmh),
                Some(1),
                &["contradicts"],
            ),
            ("72\n90\n", None, Some(1), &["bare numbers", "--speed-unit"]),
            (
                "80\n81\nfast\n",
                Some(SpeedUnit::Kmh),
                Some(3),
                &["\"fast\" is not a number"],
            ),
            ("80\n0\n", Some(SpeedUnit::Kmh), Some(2), &["> 0"]),
            (
                "t,speed_kmh\na,72\nb\n",
                None,
                Some(3),
                &["1 field(s); the header (line 1) has 2"],
            ),
            ("speed_kmh\n72,1\n", None, Some(2), &["2 field(s)"]),
            (
                "speed_kmh\n\"72\n90\n",
                None,
                Some(2),
                &["column 1", "unterminated quote"],
            ),
        ] {
            assert_eq!(
                refused(parse_speed_log(text, unit), needles),
                line,
                "{text:?}"
            );
        }
        for (text, needle) in [
            ("speed_kmh\n72\n", "1 speed(s) in the file; at least 2"),
            ("speed_kmh\n", "0 speed(s)"),
            ("", "no speeds in the file"),
            ("# nothing\n\n", "no speeds in the file"),
        ] {
            assert_eq!(
                refused(parse_speed_log(text, None), &[needle]),
                None,
                "{text:?}"
            );
        }
    }

    #[test]
    fn the_unit() {
        assert_eq!("kmh".parse::<SpeedUnit>().unwrap(), SpeedUnit::Kmh);
        assert_eq!(" MS ".parse::<SpeedUnit>().unwrap(), SpeedUnit::Ms);
        assert!("km/h".parse::<SpeedUnit>().is_err());
        assert_eq!(SpeedUnit::Kmh.to_string(), "kmh");
        assert_eq!(SpeedUnit::Ms.column(), "speed_ms");
        #[derive(serde::Deserialize)]
        struct Site {
            speed_unit: SpeedUnit,
        }
        let s: Site = toml::from_str("speed_unit = \"ms\"").unwrap();
        assert_eq!(s.speed_unit, SpeedUnit::Ms);
        assert!(toml::from_str::<Site>("speed_unit = \"mph\"").is_err());
    }
}

mod profile {
    use super::*;

    #[test]
    fn accepted_forms_in_their_units() {
        for text in [
            "x,z\n0,1e-6\n0.001,2e-6\n0.002,3e-6\n",
            "X,Z\n0,1e-6\n0.001,2e-6\n0.002,3e-6\n",
            "x_m,z_m\n0,1e-6\n0.001,2e-6\n0.002,3e-6\n",
            "x_mm,z_mm\n0,1e-3\n1,2e-3\n2,3e-3\n",
            "x_mm,z_um\n0,1\n1,2\n2,3\n",
            "# measured\n\nid,z_um,x_mm,note\na,1,0,\nb,2,1,\"q, r\"\n\nc,3,2,\n# end\n",
            " x , z \n 0 , 1e-6 \n0.001,2e-6\n0.002,3e-6\n\n\n",
            "\u{feff}x,z\r\n0,1e-6\r\n0.001,2e-6\r\n0.002,3e-6\r\n",
        ] {
            let p = parse_profile(text).unwrap();
            assert_eq!((p.x0, p.spacing), (0.0, 0.001), "{text:?}");
            let z: Vec<f64> = p.heights.iter().map(|h| h * 1e6).collect();
            for (a, b) in z.iter().zip([1.0, 2.0, 3.0]) {
                assert!((a - b).abs() < 1e-12, "{text:?}: {z:?}");
            }
        }
        // Any first position; steps within 0.1 % of the mean spacing.
        let p = parse_profile("x,z\n0.5,0\n0.501,0\n0.502,0\n").unwrap();
        assert_eq!(p.x0, 0.5);
        assert!((p.spacing - 0.001).abs() < 1e-15);
        assert!(p.from_origin().is_err());
        let p = parse_profile("x,z\n0,0\n0.0010009,0\n0.002,0\n").unwrap();
        assert_eq!(p.from_origin().unwrap().spacing, 0.001);
    }

    #[test]
    fn refusals_name_the_line_and_column() {
        for (text, line, needles) in [
            (
                "x,z\n0,0\n0.001,abc\n",
                Some(3),
                &["profile line 3, column 2: z = \"abc\" is not a number"][..],
            ),
            (
                "x,z\n0,0\n0.001,NaN\n",
                Some(3),
                &["column 2", "\"NaN\"", "finite"],
            ),
            (
                "x,z\n0,0\n0.001,0\n0.0025,0\n0.003,0\n",
                Some(4),
                &["column 1", "x = 0.0025", "uniformly spaced", "0.1 %"],
            ),
            (
                "x,z\n0,0\n0.0010011,0\n0.002,0\n",
                Some(3),
                &["uniformly spaced"],
            ),
            (
                "x,z\n0,0\n0.002,0\n0.001,0\n",
                Some(4),
                &["x = 0.001: positions must increase (previous x = 0.002)"],
            ),
            ("x,z\n0,0\n0,0\n", Some(3), &["increase"]),
            (
                "x,h\n0,0\n0.001,0\n",
                Some(1),
                &["no height column", "\"z\"", "\"z_um\"", "\"h\""],
            ),
            (
                "# c\npos,z\n0,0\n1,0\n",
                Some(2),
                &["no position column", "\"x_mm\""],
            ),
            (
                "x,z\n0,0\n0.001\n",
                Some(3),
                &["1 field(s); the header (line 1) has 2"],
            ),
            ("x,z\n0,\"0\n", Some(2), &["unterminated quote"]),
        ] {
            assert_eq!(refused(parse_profile(text), needles), line, "{text:?}");
        }
        for (text, needle) in [
            ("", "empty"),
            ("# only\n", "empty"),
            ("x,z\n", "0 data row(s); need at least 2"),
            ("x,z\n0,0\n", "1 data row(s)"),
            ("x,z\n-1e308,0\n1.7e308,0\n", "not finite"),
        ] {
            assert_eq!(refused(parse_profile(text), &[needle]), None, "{text:?}");
        }
    }

    #[test]
    fn roughness_profiles_need_64_samples() {
        let text = |n: usize| -> String {
            std::iter::once("x_mm,z_um\n".to_string())
                .chain((0..n).map(|j| format!("{j},{}\n", j % 3)))
                .collect()
        };
        let r = parse_roughness_profile(&text(64)).unwrap();
        assert_eq!((r.spacing, r.heights.len(), r.heights[2]), (1e-3, 64, 2e-6));
        refused(
            parse_roughness_profile(&text(63)),
            &["63", "at least 64 samples"],
        );
    }
}

/// Heights implausible in the unit they are read in (docs/formats.md,
/// "Plausible heights").
mod plausible_heights {
    use super::*;

    /// 200 samples at 1 mm of `amp` sin(j / 5) under `header`.
    fn sine(header: &str, amp: f64) -> String {
        std::iter::once(format!("{header}\n"))
            .chain(
                (0..200)
                    .map(|j| format!("{},{:?}\n", j as f64 * 1e-3, amp * (j as f64 / 5.0).sin())),
            )
            .collect()
    }

    #[test]
    fn bounds_are_as_documented() {
        assert_eq!(MAX_PROFILE_HEIGHT, 1e-2);
        assert_eq!(MAX_ROUGHNESS_RANGE, 5e-3);
        assert_eq!(MIN_ROUGHNESS_RANGE, 1e-9);
    }

    #[test]
    fn plausible_roughness_in_every_unit_is_accepted() {
        for (header, amp) in [
            ("x,z", 2e-5),
            ("x_m,z_m", 1e-3),
            ("x,z_mm", 0.02),
            ("x,z_um", 30.0),
            ("x,z_um", 1e-2),
        ] {
            let r = parse_roughness_profile(&sine(header, amp)).unwrap();
            assert_eq!(r.heights.len(), 200, "{header}");
        }
        // A flat profile, and an offset or a drift are not roughness.
        assert!(parse_roughness_profile(&sine("x,z_um", 0.0)).is_ok());
        let offset: String = std::iter::once("x,z\n".to_string())
            .chain((0..100).map(|j| format!("{},{}\n", j as f64 * 1e-3, 0.5 + j as f64 * 1e-3)))
            .collect();
        assert!(parse_roughness_profile(&offset).is_ok());
        assert!(
            parse_profile(&offset).is_err(),
            "|z| 0.5 m is not a rail surface"
        );
    }

    #[test]
    fn unit_mistakes_are_named() {
        for (header, amp, needles) in [
            (
                "x,z",
                0.4,
                &[
                    "column z is read in metres",
                    "not a rail roughness",
                    "name the column z_mm",
                ][..],
            ),
            ("x,Z_M", 0.05, &["column Z_M is read in metres", "z_mm"]),
            (
                "x,z_mm",
                30.0,
                &["column z_mm is read in millimetres", "name the column z_um"],
            ),
            ("x_mm,z_mm", 8.0, &["not a rail roughness"]),
            (
                "x,z_um",
                2e-5,
                &[
                    "column z_um is read in micrometres",
                    "below any roughness",
                    "name the column z_m",
                ],
            ),
            (
                "x,z_mm",
                1e-8,
                &["below any roughness", "name the column z_m"],
            ),
        ] {
            let line = refused(parse_roughness_profile(&sine(header, amp)), needles);
            assert!(line.is_some_and(|l| l >= 2), "{header}: {line:?}");
        }
    }

    #[test]
    fn simulate_profiles_have_a_looser_bound() {
        assert!(parse_profile("x,z\n0,0\n0.001,0.009\n").is_ok());
        assert!(parse_profile("x,z_mm\n0,0\n0.001,-9.9\n").is_ok());
        assert_eq!(
            refused(
                parse_profile("x,z\n0,0.05\n0.001,-0.85\n0.002,0.1\n"),
                &[
                    "profile line 3, column 2: column z is read in metres: heights up to |z| = 0.85 m \
                     are not a rail surface",
                    "name the column z_mm",
                ],
            ),
            Some(3)
        );
        refused(
            parse_profile("x,z_um\n0,0\n0.001,2e4\n"),
            &["check the unit"],
        );
    }
}

mod third_octave {
    use super::*;

    #[test]
    fn roughness_spectra() {
        for text in [
            "wavelength_m,level_db\n0.08,5\n0.063,-3\n",
            "wavelength_mm,level_db\n80,5\n63,-3\n",
            "# bands\nWavelength_MM,Level_dB,note\n80,5,a\n\n63,-3,b\n",
        ] {
            let b = parse_third_octave_spectrum(text).unwrap();
            assert_eq!(b.len(), 2, "{text:?}");
            assert!((b[0].wavelength - 0.08).abs() < 1e-15 && b[0].level_db == 5.0);
            assert!((b[1].wavelength - 0.063).abs() < 1e-15 && b[1].level_db == -3.0);
        }
        // Any wavelength is a band centre here, and a band may repeat.
        assert_eq!(
            parse_third_octave_spectrum("wavelength_m,level_db\n0.07,1\n0.07,2\n")
                .unwrap()
                .len(),
            2
        );
    }

    #[test]
    fn limit_spectra_name_standard_bands() {
        let l = parse_limit_spectrum("wavelength_mm,level_db\n63,10\n31.5,5\n100,16\n").unwrap();
        let idx: Vec<i32> = l.iter().map(|(b, _)| b.index).collect();
        assert_eq!(idx, vec![-12, -15, -10]);
        assert_eq!(l[1].1, 5.0);
        // The exact centre 10^(-1.2) m = 63.1 mm names the 63 mm band too.
        let l = parse_limit_spectrum("wavelength_m,level_db\n0.0631,10\n").unwrap();
        assert_eq!(l[0].0.nominal_mm, 63.0);
    }

    #[test]
    fn refusals_name_the_line_and_column() {
        for (text, line, needles) in [
            (
                "wavelength_m,level_db\n0.08,loud\n",
                Some(2),
                &["spectrum line 2, column 2: level_db = \"loud\" is not a number"][..],
            ),
            (
                "wavelength_m,level_db\n-0.08,5\n",
                Some(2),
                &["column 1", "must be > 0"],
            ),
            ("wavelength_m,level_db\n0.08,inf\n", Some(2), &["finite"]),
            (
                "w,level_db\n0.08,5\n",
                Some(1),
                &["missing column \"wavelength_m\"", "\"w\""],
            ),
            (
                "wavelength_m,level\n0.08,5\n",
                Some(1),
                &["missing column \"level_db\""],
            ),
        ] {
            assert_eq!(
                refused(parse_third_octave_spectrum(text), needles),
                line,
                "{text:?}"
            );
        }
        for (text, needle) in [("", "empty"), ("wavelength_m,level_db\n", "no bands")] {
            assert_eq!(refused(parse_third_octave_spectrum(text), &[needle]), None);
            assert_eq!(refused(parse_limit_spectrum(text), &[needle]), None);
        }
        assert_eq!(
            refused(
                parse_limit_spectrum("wavelength_mm,level_db\n35,10\n"),
                &[
                    "limit spectrum line 2, column 1: wavelength_mm = 35: not the centre of a standard"
                ]
            ),
            Some(2)
        );
        assert_eq!(
            refused(
                parse_limit_spectrum("# l\nwavelength_mm,level_db\n63,10\n63,11\n"),
                &["wavelength_mm = 63: band given twice (first on line 3)"]
            ),
            Some(4)
        );
    }
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    /// Text a parser may meet: numbers in every form, words, separators,
    /// quotes, comments, line ends.
    fn numeric_text() -> impl Strategy<Value = String> {
        let token = prop_oneof![
            any::<f64>().prop_map(|v| format!("{v}")),
            any::<f64>().prop_map(|v| format!("{v:e}")),
            (-1e6f64..1e6).prop_map(|v| format!("{v:.3}")),
            (0u32..1000).prop_map(|v| v.to_string()),
            Just("nan".to_string()),
            Just("-inf".to_string()),
            Just("1e400".to_string()),
            Just(String::new()),
            Just(",".to_string()),
            Just("\"".to_string()),
            Just("#".to_string()),
            Just(" ".to_string()),
            Just("\n".to_string()),
            Just("\r".to_string()),
            Just("x".to_string()),
            Just("speed_kmh".to_string()),
            Just("x_mm,z_um".to_string()),
            Just("wavelength_mm,level_db".to_string()),
        ];
        proptest::collection::vec(token, 0..60).prop_map(|t| t.concat())
    }

    /// The two TOML parsers and the TOML form of each table1 file.
    fn toml_parsers(text: &str) {
        let _ = ModalModel::from_toml_str(text);
        let _ = PhysicalParameters::from_toml_str(text);
    }

    /// A TOML file of the modal model or the physical parameters with
    /// every number replaced by one of `values` (cycled).
    fn with_numbers(template: &str, values: &[String]) -> String {
        let mut k = 0;
        template
            .lines()
            .map(|l| match l.split_once(" = ") {
                Some((key, v)) if v.trim().parse::<f64>().is_ok() && !values.is_empty() => {
                    k += 1;
                    format!("{key} = {}", values[(k - 1) % values.len()])
                }
                _ => l.to_string(),
            })
            .collect::<Vec<_>>()
            .join("\n")
    }

    /// TOML numbers of every kind: any double, huge, tiny, signed, NaN,
    /// infinities, integers, and a few non-numbers.
    fn toml_number() -> impl Strategy<Value = String> {
        prop_oneof![
            any::<f64>().prop_map(|v| format!("{v:e}")),
            (-1e6f64..1e6).prop_map(|v| format!("{v:?}")),
            (-1000i64..1000).prop_map(|v| v.to_string()),
            Just("nan".to_string()),
            Just("-inf".to_string()),
            Just("+inf".to_string()),
            Just("1e308".to_string()),
            Just("1e-320".to_string()),
            Just("0".to_string()),
            Just("-0.0".to_string()),
            Just("\"1.0\"".to_string()),
            Just("[1.0]".to_string()),
            Just("true".to_string()),
        ]
    }

    fn all_parsers(text: &str) {
        let _ = parse_speed_ratios(text);
        for unit in [None, Some(SpeedUnit::Kmh), Some(SpeedUnit::Ms)] {
            let _ = parse_speed_log(text, unit);
        }
        let _ = parse_profile(text).map(|p| p.from_origin());
        let _ = parse_roughness_profile(text);
        let _ = parse_third_octave_spectrum(text);
        let _ = parse_limit_spectrum(text);
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, .. ProptestConfig::default() })]

        /// Random bytes (as the lossy UTF-8 a file reader would give) never
        /// make a parser panic.
        #[test]
        fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
            all_parsers(&String::from_utf8_lossy(&bytes));
        }

        /// Random numeric text never makes a parser panic, alone or under
        /// each format's header.
        #[test]
        fn random_numeric_text_never_panics(text in numeric_text()) {
            all_parsers(&text);
            for header in ["speed_kmh\n", "t,speed\n", "x,z\n", "x_mm,z_um\n", "wavelength_mm,level_db\n"] {
                all_parsers(&format!("{header}{text}"));
            }
        }

        /// Random bytes never make a TOML parser panic.
        #[test]
        fn random_bytes_never_panic_toml(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
            toml_parsers(&String::from_utf8_lossy(&bytes));
        }

        /// Any numbers in the modal-model and physical-parameter files never
        /// make their parsers panic; a file that is accepted has only
        /// finite values.
        #[test]
        fn random_numbers_never_panic_toml(values in proptest::collection::vec(toml_number(), 1..20)) {
            let model = corrugation::physical::table1_model().to_toml_string();
            if let Ok(m) = ModalModel::from_toml_str(&with_numbers(&model, &values)) {
                prop_assert!(m.mean_speed().is_finite() && m.modes().iter().all(|x| x.modal_mass.is_finite()));
                prop_assert!(m.static_force_fraction().is_finite());
            }
            let physical = PhysicalParameters::table1().to_toml_string();
            if let Ok(p) = PhysicalParameters::from_toml_str(&with_numbers(&physical, &values)) {
                prop_assert!(p.wheel_load.is_finite() && p.poisson_ratio.is_finite());
                let _ = corrugation::physical::derive(&p);
            }
        }

        /// Profiles of random heights in every unit never make the profile
        /// parsers panic (the plausibility checks included).
        #[test]
        fn random_heights_never_panic(
            header in prop_oneof![Just("x,z"), Just("x_mm,z_mm"), Just("x,z_um"), Just("x_m,z_m")],
            z in proptest::collection::vec(any::<f64>(), 2..100),
        ) {
            let text: String = std::iter::once(format!("{header}\n"))
                .chain(z.iter().enumerate().map(|(j, h)| format!("{j}e-3,{h:e}\n")))
                .collect();
            all_parsers(&text);
        }

        /// Speed ratios written in round-trip form read back exactly.
        #[test]
        fn speed_ratios_round_trip(a in proptest::collection::vec(1e-6f64..1e6, 1..50)) {
            let text: String = a.iter().map(|v| format!("{v:?}\n")).collect();
            // Beyond the plausible ratios (0.05 to 5) the file is read as
            // written when implausible values are allowed.
            let mut allow = corrugation::plausible::Plausibility::allowing();
            prop_assert_eq!(corrugation::formats::parse_speed_ratios_with(&text, &mut allow).unwrap(), a);
        }

        /// A speed log in km/h reads back as v / 3.6 m/s (to one rounding).
        #[test]
        fn speed_logs_round_trip(v in proptest::collection::vec(1.0f64..400.0, 2..50)) {
            let text: String = std::iter::once("n,speed_kmh\n".to_string())
                .chain(v.iter().enumerate().map(|(k, s)| format!("{k},{s:?}\n")))
                .collect();
            let got = parse_speed_log(&text, None).unwrap();
            for (g, s) in got.iter().zip(&v) {
                prop_assert!((g - s / 3.6).abs() <= 1e-15 * g);
            }
        }

        /// A uniform grid from any origin reads back with its spacing and
        /// its heights.
        #[test]
        fn profiles_round_trip(
            x0 in -10.0f64..10.0,
            dx in 1e-5f64..1e-2,
            z in proptest::collection::vec(-1e-3f64..1e-3, 2..80),
        ) {
            let text: String = std::iter::once("x,z\n".to_string())
                .chain(z.iter().enumerate().map(|(j, h)| format!("{:?},{h:?}\n", x0 + j as f64 * dx)))
                .collect();
            let p = parse_profile(&text).unwrap();
            prop_assert_eq!(p.x0, x0);
            prop_assert!((p.spacing / dx - 1.0).abs() < 1e-6);
            prop_assert_eq!(p.heights, z);
        }
    }
}

/// A profile file is read without a string per field where no data line
/// holds a quote (the quick path of `parse_profile`); quoting one whole
/// cell, which the CSV reading unquotes to the same text, sends the file
/// through the general table reader. Both must give the same profile, or
/// the same refusal on the same line.
mod quick_profile_reader {
    use super::*;
    use proptest::prelude::*;

    fn cell() -> impl Strategy<Value = String> {
        prop_oneof![
            8 => (-1e-3f64..1e-3).prop_map(|v| format!("{v}")),
            1 => Just("abc".to_string()),
            1 => Just(String::new()),
            1 => Just("nan".to_string()),
            1 => Just(" 1e-6 ".to_string()),
        ]
    }

    /// (header, rows of cells, line end, a cell to quote (row, column)).
    fn file() -> impl Strategy<Value = (String, Vec<Vec<String>>, &'static str, (usize, usize))> {
        let header = prop_oneof![
            Just("x,z"),
            Just("x_mm,z_um"),
            Just("z,x"),
            Just(" X , Z ,extra"),
            Just("t,z")
        ];
        let width = prop_oneof![6 => Just(None), 1 => (1usize..4).prop_map(Some)];
        (
            header,
            proptest::collection::vec((cell(), width, 0u8..12), 0..30),
            prop_oneof![Just("\n"), Just("\r\n")],
            (0usize..30, 0usize..3),
        )
            .prop_map(|(h, rows, end, q)| {
                let cols = h.split(',').count();
                let rows = rows
                    .into_iter()
                    .enumerate()
                    .map(|(j, (z, w, gap))| {
                        // x increasing by 0.001 m (a gap of 0 or 11 breaks it).
                        let x = format!("{}", (j as f64 + if gap == 0 { 0.5 } else { 0.0 }) * 1e-3);
                        let mut r: Vec<String> = vec![x, z];
                        r.extend((2..cols).map(|k| k.to_string()));
                        r.truncate(w.unwrap_or(cols).max(1));
                        if gap == 11 {
                            r.insert(0, "# comment".to_string());
                            r.truncate(1);
                        }
                        r
                    })
                    .collect();
                (h.to_string(), rows, end, q)
            })
    }

    fn text(h: &str, rows: &[Vec<String>], end: &str, quote: Option<(usize, usize)>) -> String {
        let mut s = format!("{h}{end}");
        for (j, r) in rows.iter().enumerate() {
            let cells: Vec<String> = r
                .iter()
                .enumerate()
                .map(|(c, v)| {
                    if quote == Some((j, c)) && !v.starts_with('#') {
                        format!("\"{}\"", v.trim())
                    } else {
                        v.clone()
                    }
                })
                .collect();
            s.push_str(&cells.join(","));
            s.push_str(end);
        }
        s
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, .. ProptestConfig::default() })]
        #[test]
        fn quick_and_general_readers_agree((h, rows, end, (qr, qc)) in file()) {
            let plain = text(&h, &rows, end, None);
            let quoted = text(&h, &rows, end, Some((qr % rows.len().max(1), qc)));
            let show = |t: &str| match parse_profile(t) {
                Ok(p) => format!("ok {p:?}"),
                Err(e) => format!("err {e} line {:?}", e.line()),
            };
            prop_assert_eq!(show(&plain), show(&quoted), "{:?} / {:?}", plain, quoted);
        }
    }

    /// The quick path reads the paper's 30,000-point profile as the
    /// general one does (one quoted cell forces the latter).
    #[test]
    fn a_long_profile_reads_the_same_either_way() {
        let mut plain = String::from("x,z\n");
        for j in 0..30_000 {
            plain.push_str(&format!(
                "{:?},{:?}\n",
                j as f64 * 2e-4,
                1e-6 * (j as f64 * 0.37).sin()
            ));
        }
        let quoted = plain.replacen("x,z\n0.0,", "x,z\n\"0.0\",", 1);
        assert_ne!(plain, quoted);
        let (a, b) = (
            parse_profile(&plain).unwrap(),
            parse_profile(&quoted).unwrap(),
        );
        assert_eq!(a, b);
        assert_eq!(a.heights.len(), 30_000);
        assert_eq!(a.heights[1], 1e-6 * 0.37f64.sin());
    }
}
