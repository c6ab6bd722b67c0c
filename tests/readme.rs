//! The README's complete example aircraft file parses and builds all three
//! models: the documentation cannot drift from the schema.

#[test]
fn readme_example_aircraft_is_valid() {
    let readme = include_str!("../README.md");
    let start = readme
        .find("<!-- readme-example-aircraft -->")
        .expect("marker");
    let block = &readme[start..];
    let body = block
        .split("```toml\n")
        .nth(1)
        .and_then(|b| b.split("```").next())
        .expect("toml block");
    let v = flexdyn::vehicle::parse(
        "README example",
        body,
        Some(flexdyn::vehicle::FileFormat::Toml),
    )
    .expect("README example parses");
    assert_eq!(v.n_modes(), 1);
    assert_eq!(v.n_controls(), 1);
    // reference 3, mass 2, flight 2, rigid 7, control 3, mode 9 + 3 arrays of 1 + slope
    assert_eq!(v.params().len(), 3 + 2 + 2 + 7 + 3 + 9 + 3 + 1);
    for k in flexdyn::model::ModelKind::ALL {
        let m = flexdyn::model::assemble(&v, k).expect("model");
        flexdyn::analysis::modes(&m).expect("poles");
    }
}

/// The README's geometry example parses, derives its tables and builds all
/// three models.
#[test]
fn readme_example_geometry_is_valid() {
    let readme = include_str!("../README.md");
    let start = readme
        .find("<!-- readme-example-geometry -->")
        .expect("marker");
    let body = readme[start..]
        .split("```toml\n")
        .nth(1)
        .and_then(|b| b.split("```").next())
        .expect("toml block");
    let v = flexdyn::vehicle::parse(
        "README geometry example",
        body,
        Some(flexdyn::vehicle::FileFormat::Toml),
    )
    .expect("README geometry example parses");
    assert!(v.derives_from_geometry());
    assert_eq!(v.n_controls(), 1);
    assert!(v.rigid.cl_alpha > 3.0 && v.controls[0].cl > 0.1);
    assert!(v.modes[0].pitch_slope.is_some());
    for k in flexdyn::model::ModelKind::ALL {
        let m = flexdyn::model::assemble(&v, k).expect("model");
        flexdyn::analysis::modes(&m).expect("poles");
    }
}

/// The docs point to files in the repository: no reference to the
/// out-of-tree REFERENCE-DATA.md remains in the README, docs or studies;
/// docs/CONVENTIONS.md holds the conventions and provenance; the licences
/// Cargo.toml declares are present; the README says how to install.
#[test]
fn docs_are_self_contained() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut texts = vec![root.join("README.md")];
    for dir in ["docs", "studies", "studies/maewing1", "studies/maewing2"] {
        for e in std::fs::read_dir(root.join(dir)).unwrap() {
            let p = e.unwrap().path();
            if matches!(p.extension().and_then(|x| x.to_str()), Some("md" | "toml")) {
                texts.push(p);
            }
        }
    }
    for p in &texts {
        let t = std::fs::read_to_string(p).unwrap();
        assert!(
            !t.contains("REFERENCE-DATA"),
            "{} cites REFERENCE-DATA",
            p.display()
        );
        assert!(!t.contains("[RD]"), "{} uses the old [RD] tag", p.display());
    }
    let conv = std::fs::read_to_string(root.join("docs/CONVENTIONS.md")).unwrap();
    for needle in [
        "Z_alpha / V",
        "per `(rate / V)`",
        "1/12 slug ft^2",
        "q_cb = q + sum_i theta_i(cb) etadot_i",
        "(c_k v_i)(w_i b_j)",
        "## mAEWing1 inputs",
        "## mAEWing2 inputs",
        "Metrics_DKS.xml",
    ] {
        assert!(conv.contains(needle), "CONVENTIONS.md lacks {needle}");
    }
    let cargo = std::fs::read_to_string(root.join("Cargo.toml")).unwrap();
    assert!(cargo.contains("license = \"MIT OR Apache-2.0\""));
    let mit = std::fs::read_to_string(root.join("LICENSE-MIT")).unwrap();
    let apache = std::fs::read_to_string(root.join("LICENSE-APACHE")).unwrap();
    assert!(mit.contains("Permission is hereby granted, free of charge"));
    assert!(apache.contains("Apache License") && apache.contains("Version 2.0"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    assert!(readme.contains("cargo install --path ."));
    // Every docs/ path the README names exists.
    for part in readme.split("docs/").skip(1) {
        let name: String = part
            .chars()
            .take_while(|c| c.is_alphanumeric() || matches!(c, '/' | '_' | '.' | '-'))
            .collect();
        let name = name.trim_end_matches('.');
        if name.ends_with(".svg") || name.ends_with(".md") {
            assert!(
                root.join("docs").join(name).exists(),
                "README names docs/{name}"
            );
        }
    }
}
