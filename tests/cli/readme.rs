//! The documentation's examples are valid and its links resolve: the
//! complete example aircraft files (docs/aircraft-file.md, docs/geometry.md)
//! parse and build all three models, the README's library and study examples
//! run, every complete aircraft file shown in README.md or docs/ parses, every
//! relative link points at a file, and the README stays a short front door.
//! The documentation cannot drift from the schema.

use std::path::{Path, PathBuf};

// The README's library example, verbatim (`readme_library_example_runs`
// checks that README.md shows exactly the text between the two markers).
// readme-library-example-begin
use flexdyn::{Aircraft, Query};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut ac = Aircraft::load("studies/maewing1.toml")?;
    // Short period (paper Table 5: [13.94, 0.68]) and body-freedom flutter,
    // with exact gradients in two parameters.
    let q = Query::new(["short_period.wn", "short_period.zeta", "flutter.speed"])
        .wrt(["mass.iyy", "modes[0].frequency_hz"])
        .range("30kt..150kt");
    let out = ac.evaluate(&q)?;
    let (wn, zeta) = (out.value(0)?.value, out.value(1)?.value);
    println!("short period: wn {wn:.2} rad/s, zeta {zeta:.3}");
    let vf = out.value(2)?;
    println!("flutter {:.2} ft/s, d/dp {:?}", vf.value, vf.gradient);

    // A stiffer first mode, evaluated the same way.
    ac.set("modes[0].frequency_hz", 7.0)?;
    let vf = ac.evaluate(&q)?.value(2)?.value;
    println!("now flutter at {vf:.2} ft/s");
    Ok(())
}
// readme-library-example-end

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The body of the first fenced block of language `lang` after `marker`.
fn block_after<'a>(text: &'a str, marker: &str, lang: &str) -> &'a str {
    let start = text
        .find(marker)
        .unwrap_or_else(|| panic!("marker {marker}"));
    text[start..]
        .split(&format!("```{lang}\n"))
        .nth(1)
        .and_then(|b| b.split("```").next())
        .unwrap_or_else(|| panic!("{lang} block after {marker}"))
}

/// README.md and every Markdown file under docs/, recursively.
fn doc_files() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().and_then(|x| x.to_str()) == Some("md") {
                out.push(p);
            }
        }
    }
    let mut out = vec![root().join("README.md")];
    walk(&root().join("docs"), &mut out);
    out
}

/// The text outside fenced code blocks, with inline code spans blanked
/// (so that `A[q,alpha](..)`-like code is not taken for a link).
fn prose(text: &str) -> String {
    let mut fenced = false;
    let mut kept = String::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            kept.push('\n');
            continue;
        }
        if !fenced {
            kept.push_str(line);
        }
        kept.push('\n');
    }
    let mut in_code = false;
    kept.chars()
        .map(|c| {
            if c == '`' {
                in_code = !in_code;
                ' '
            } else if in_code && c != '\n' {
                ' '
            } else {
                c
            }
        })
        .collect()
}

/// The targets of the inline Markdown links and images of `text`.
fn link_targets(text: &str) -> Vec<String> {
    let p = prose(text);
    p.match_indices("](")
        .filter_map(|(i, _)| {
            let rest = &p[i + 2..];
            let end = rest.find(')')?;
            let target = rest[..end].split_whitespace().next().unwrap_or("");
            Some(target.trim_matches(|c| c == '<' || c == '>').to_string())
        })
        .collect()
}

/// The ```toml blocks of `text`: (line of the fence, the HTML comment line
/// right before it if any, body).
fn toml_blocks(text: &str) -> Vec<(usize, Option<String>, String)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        if lines[i].trim_start().starts_with("```toml") {
            let marker = lines[..i]
                .iter()
                .rev()
                .find(|l| !l.trim().is_empty())
                .filter(|l| l.trim_start().starts_with("<!--"))
                .map(|l| l.trim().to_string());
            let mut body = String::new();
            let mut j = i + 1;
            while j < lines.len() && !lines[j].trim_start().starts_with("```") {
                body.push_str(lines[j]);
                body.push('\n');
                j += 1;
            }
            out.push((i + 1, marker, body));
            i = j;
        }
        i += 1;
    }
    out
}

#[test]
fn readme_example_aircraft_is_valid() {
    let doc = include_str!("../../docs/aircraft-file.md");
    let body = block_after(doc, "<!-- readme-example-aircraft -->", "toml");
    let v = flexdyn::parse(
        "README example",
        body,
        Some(flexdyn::vehicle::FileFormat::Toml),
    )
    .expect("README example parses");
    assert_eq!(v.n_modes(), 1);
    assert_eq!(v.n_controls(), 1);
    // reference 3, mass 2, flight 2, rigid 9, control 3, mode 10 + 3 arrays of 1 + slope
    assert_eq!(v.params().len(), 3 + 2 + 2 + 9 + 3 + 10 + 3 + 1);
    for k in flexdyn::model::ModelKind::ALL {
        let m = flexdyn::model::assemble(&v, k).expect("model");
        flexdyn::analysis::modes(&m).expect("poles");
    }
}

/// The README's geometry example parses, derives its tables and builds all
/// three models.
#[test]
fn readme_example_geometry_is_valid() {
    let doc = include_str!("../../docs/geometry.md");
    let body = block_after(doc, "<!-- readme-example-geometry -->", "toml");
    let v = flexdyn::parse(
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
    let root = root();
    let mut texts = vec![root.join("README.md")];
    for dir in [
        "docs",
        "docs/commands",
        "studies",
        "studies/maewing1",
        "studies/maewing2",
    ] {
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

/// The README's library example is exactly the code at the top of this
/// file, which runs: it compiles against the crate and its numbers hold.
#[test]
fn readme_library_example_runs() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let shown = readme
        .split("```rust\n")
        .nth(1)
        .and_then(|b| b.split("```").next())
        .expect("README has a rust block");
    let this = include_str!("readme.rs");
    let begin = "// readme-library-example-begin\n";
    let start = this.find(begin).expect("begin marker") + begin.len();
    let end = this
        .find("// readme-library-example-end")
        .expect("end marker");
    assert_eq!(
        shown,
        &this[start..end],
        "README's library example differs from tests/cli/readme.rs"
    );
    main().expect("the README's library example runs");
    // What it prints: the paper's short period and body-freedom flutter
    // (64.06 kt, the crossing of the shipped file, 1 kt = 1.68781 ft/s).
    let mut ac = Aircraft::load(root().join("studies/maewing1.toml")).unwrap();
    let q = Query::new(["short_period.wn", "short_period.zeta", "flutter.speed"])
        .wrt(["mass.iyy", "modes[0].frequency_hz"])
        .range("30kt..150kt");
    let out = ac.evaluate(&q).unwrap();
    let v = out.values().unwrap();
    assert!((v[0].value - 13.94).abs() < 0.3 && (v[1].value - 0.68).abs() < 0.03);
    assert!((v[2].value / 1.68781 - 64.06).abs() < 0.05);
    assert_eq!(v[2].gradient.len(), 2);
    // the gradient is the one the lower layers give (one evaluation path)
    let design = flexdyn::evaluate::Design::with_variables(
        ac.vehicle().clone(),
        &["mass.iyy", "modes[0].frequency_hz"],
    )
    .unwrap();
    let req = flexdyn::evaluate::Request::new(
        flexdyn::model::ModelKind::Elastic,
        flexdyn::evaluate::Output::parse_list("flutter.speed").unwrap(),
    )
    .with_range("30kt..150kt", design.vehicle())
    .unwrap()
    .jacobian();
    let e = flexdyn::evaluate::evaluate(&design, &req).unwrap();
    let g = e.jacobian().unwrap();
    let grad = &v[2].gradient;
    assert_eq!((g[(0, 0)], g[(0, 1)]), (grad[0], grad[1]));
    // a stiffer first mode (6.07 -> 7 Hz) moves the body-freedom crossing
    // up, as the exact gradient predicts
    let before = v[2].value;
    assert!(grad[1] > 0.0, "{grad:?}");
    ac.set("modes[0].frequency_hz", 7.0).unwrap();
    assert!(ac.evaluate(&q).unwrap().value(2).unwrap().value > before);
    // an invalid value is refused, naming the parameter, and changes nothing
    let e = ac.set("modes[0].damping", 1.5).unwrap_err();
    assert_eq!(e.field.as_deref(), Some("modes[0].damping"));
    assert_eq!(ac.vehicle().modes[0].damping, 0.02);
}

/// The README's study example loads and runs next to the shipped mAEWing2
/// file, with the sections it shows; the command it gives matches its name.
#[test]
fn readme_example_study_runs() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let body = block_after(&readme, "<!-- readme-example-study -->", "toml");
    assert!(body.contains("name = \"my_study\""));
    assert!(body.contains("aircraft = \"maewing2.toml\""));
    assert!(readme.contains("flexdyn run studies/my_study.toml"));
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("readme_study");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(
        root().join("studies/maewing2.toml"),
        dir.join("maewing2.toml"),
    )
    .unwrap();
    let path = dir.join("my_study.toml");
    std::fs::write(&path, body).unwrap();
    let loaded = flexdyn::study::load(&path).expect("the README study loads");
    let (_, report) = flexdyn::study::run(&loaded).expect("the README study runs");
    for needle in [
        "## Poles",
        "## Flutter",
        "## Sensitivities",
        "`flutter.speed`",
    ] {
        assert!(report.contains(needle), "report lacks {needle}");
    }
}

/// The documentation keeps the Python examples that
/// `python/tests/test_readme.py` runs: the README's short one and the
/// OpenMDAO script of docs/python.md, each a marker, the Python block and its
/// output block right after.
#[test]
fn docs_keep_the_python_examples() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let marker = "<!-- readme-python-example -->";
    let code = block_after(&readme, marker, "python");
    assert!(code.contains("flexdyn.Aircraft.load(") && code.contains("wrt="));
    assert_eq!(block_after(&readme, marker, "text").lines().count(), 3);
    let doc = std::fs::read_to_string(root().join("docs/python.md")).unwrap();
    let marker = "<!-- readme-openmdao-example -->";
    let code = block_after(&doc, marker, "python");
    assert!(code.contains("FlexdynComp(") && code.contains("check_partials"));
    let shown = block_after(&doc, marker, "text");
    let lines: Vec<&str> = shown.lines().collect();
    assert!(lines[0].starts_with("$ python"), "{}", lines[0]);
    assert_eq!(lines.len(), 5, "four printed lines");
    assert!(lines[4].starts_with("check_partials: worst relative difference"));
}

/// Every relative link and image of README.md and docs/**/*.md points at a
/// file that exists (anchors stripped; web links and pure anchors skipped).
#[test]
fn doc_links_resolve() {
    let mut checked = 0;
    for file in doc_files() {
        let text = std::fs::read_to_string(&file).unwrap();
        let dir = file.parent().unwrap();
        for target in link_targets(&text) {
            if target.is_empty()
                || target.starts_with('#')
                || target.starts_with("http://")
                || target.starts_with("https://")
                || target.starts_with("mailto:")
            {
                continue;
            }
            let path = target.split('#').next().unwrap();
            assert!(
                dir.join(path).exists(),
                "{}: link to {target}: no such file",
                file.display()
            );
            checked += 1;
        }
    }
    assert!(checked > 50, "only {checked} links found");
}

/// The README is a front door, not the manual.
#[test]
fn readme_is_short() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let n = readme.lines().count();
    assert!(
        n <= 300,
        "README.md has {n} lines (at most 300: the manual is docs/)"
    );
}

/// User documentation speaks of the product, not of internal issue numbers
/// ("issue 12", "issues 13", "issue #14"); docs/ARCHITECTURE.md may.
#[test]
fn no_issue_numbers_in_user_docs() {
    for file in doc_files() {
        if file.file_name().and_then(|n| n.to_str()) == Some("ARCHITECTURE.md") {
            continue;
        }
        let text = std::fs::read_to_string(&file).unwrap().to_lowercase();
        for (i, _) in text.match_indices("issue") {
            let rest = text[i + "issue".len()..].trim_start_matches('s');
            let rest = rest.trim_start_matches([' ', '\n']).trim_start_matches('#');
            assert!(
                !rest.starts_with(|c: char| c.is_ascii_digit()),
                "{}: issue number in `{}`",
                file.display(),
                text[i..].chars().take(16).collect::<String>()
            );
        }
    }
}

/// Every ```toml block of README.md and docs/ that is marked as an example
/// aircraft (an HTML marker line right before it) or is a complete aircraft
/// file (`[reference]` and `[rigid]` or `[geometry]`) parses. Study files
/// and fragments are out of scope (the README's study example runs in
/// `readme_example_study_runs`).
#[test]
fn doc_aircraft_files_parse() {
    let mut parsed = 0;
    for file in doc_files() {
        let text = std::fs::read_to_string(&file).unwrap();
        for (line, marker, body) in toml_blocks(&text) {
            let marked = marker.as_deref().is_some_and(|m| !m.contains("study"));
            let complete = body.contains("[reference]")
                && (body.contains("[rigid]") || body.contains("[geometry]"));
            if !(marked || complete) {
                continue;
            }
            let name = format!("{}:{line}", file.display());
            if let Err(e) = flexdyn::parse(&name, &body, Some(flexdyn::vehicle::FileFormat::Toml)) {
                panic!("{name}: the aircraft file does not parse: {e}");
            }
            parsed += 1;
        }
    }
    assert!(parsed >= 2, "only {parsed} aircraft files found");
}

/// The aircraft-file reference's coefficient tables are the table of names
/// (`flexdyn::vehicle::names`), rendered: a coefficient added to the source
/// without the documentation (or the reverse) fails here. With
/// `FLEXDYN_BLESS=1` the test rewrites the section instead.
#[test]
fn aircraft_file_reference_lists_the_table_of_names() {
    let section = generated_section(
        "docs/aircraft-file.md",
        "coefficient-tables",
        &flexdyn::vehicle::names::markdown_tables(),
    );
    for c in flexdyn::vehicle::names::RIGID
        .iter()
        .chain(flexdyn::vehicle::names::MODE)
    {
        assert!(section.contains(&format!("`{}`", c.key)), "{}", c.key);
    }
}

/// The output-syntax table of `docs/commands/sensitivity.md` is the one
/// grammar (`flexdyn::evaluate::output::SYNTAX`), rendered.
#[test]
fn output_reference_lists_the_output_grammar() {
    let section = generated_section(
        "docs/commands/sensitivity.md",
        "output-syntax",
        &flexdyn::evaluate::output::markdown_table(),
    );
    for s in flexdyn::evaluate::output::SYNTAX {
        assert!(section.contains(s.example), "{}", s.example);
    }
}

/// The text between `<!-- name -->` and `<!-- /name -->` of the document
/// `rel` must be `want` (a table generated from a declaration in the
/// source); with `FLEXDYN_BLESS=1` it is rewritten instead.
fn generated_section(rel: &str, name: &str, want: &str) -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(rel);
    let doc = std::fs::read_to_string(&path).expect(rel);
    let (open, close) = (format!("<!-- {name} -->"), format!("<!-- /{name} -->"));
    let start = doc.find(&open).expect("opening marker") + open.len();
    let end = doc.find(&close).expect("closing marker");
    let want = format!("\n{}\n", want.trim());
    if std::env::var_os("FLEXDYN_BLESS").is_some() {
        let text = format!("{}{want}{}", &doc[..start], &doc[end..]);
        std::fs::write(&path, text).expect(rel);
        return want;
    }
    assert_eq!(
        doc[start..end],
        want,
        "{rel}: the `{name}` section differs from its declaration in the source \
         (run with FLEXDYN_BLESS=1 to rewrite it)"
    );
    want
}
