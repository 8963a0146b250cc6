//! `compare` and `schema` on the command line: the paper's tables in exactly the one format asked
//! for (Markdown, CSV or JSON), the paper's cells beside ours, and the manual's chapters
//! (`docs/paper.md`, `docs/scenario-format.md`) holding exactly what the two commands print.

#[path = "common/cli.rs"]
mod cli;

use cli::{run, stderr, stdout};

#[test]
fn compare_prints_the_papers_tables() {
    let o = run(&["compare", "--markdown"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.contains("Table 1") && text.contains("Cycle time (%)"),
        "{text}"
    );
    let csv = stdout(&run(&["compare", "pfc", "--csv"]));
    assert_eq!(csv.lines().count(), 17, "header and 16 runs");
}

#[test]
fn compare_prints_exactly_the_one_format_asked_for() {
    let markdown = stdout(&run(&["compare", "pfc"]));
    assert!(markdown.contains("Table 1"), "Markdown by default");
    for args in [["--markdown"], ["--format=markdown"]] {
        assert_eq!(
            stdout(&run(&[&["compare", "pfc"][..], &args].concat())),
            markdown,
            "{args:?} is the default"
        );
    }
    let csv = stdout(&run(&["compare", "pfc", "--csv"]));
    assert_ne!(csv, markdown, "CSV is not Markdown");
    assert_eq!(
        stdout(&run(&["compare", "pfc", "--format", "csv"])),
        csv,
        "--csv is --format csv"
    );
    let json = stdout(&run(&["compare", "pfc", "--json"]));
    assert!(
        serde_json::from_str::<serde_json::Value>(&json).is_ok(),
        "JSON: {json}"
    );
    assert_eq!(
        stdout(&run(&["compare", "pfc", "--format", "json"])),
        json,
        "--json is --format json"
    );
    for clash in [
        &["compare", "--csv", "--json"][..],
        &["compare", "--markdown", "--csv"],
        &["compare", "--format", "csv", "--json"],
    ] {
        let o = run(clash);
        assert_eq!(o.status.code(), Some(2), "{clash:?} asks for two formats");
        assert!(stderr(&o).contains("cannot be used with"), "{}", stderr(&o));
    }
}

/// The scenario chapter's table is what `schema` prints, and its JSON lists the same fields.
#[test]
fn schema_prints_the_scenario_chapters_table_and_json_with_every_field() {
    let o = run(&["schema"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let table = stdout(&o);
    let chapter = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/docs/scenario-format.md"
    ))
    .expect("docs/scenario-format.md");
    assert!(
        chapter.contains(&table),
        "docs/scenario-format.md holds the printed table; regenerate it from `pfc-workbench schema`"
    );
    let o = run(&["schema", "--format", "json"]);
    let rows: Vec<serde_json::Value> = serde_json::from_str(&stdout(&o)).expect("JSON");
    assert_eq!(
        rows.len(),
        table.lines().count() - 2,
        "one JSON row per table row"
    );
    assert!(
        rows.iter()
            .any(|r| r["path"] == "plant.m1_kg" && r["unit"] == "kg"),
        "a field with its unit"
    );
}

/// The paper chapter's tables are what `compare` prints.
#[test]
fn the_paper_chapter_holds_the_tables_that_compare_prints() {
    let o = run(&["compare"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let chapter = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/paper.md"))
        .expect("docs/paper.md");
    assert!(
        chapter.contains(stdout(&o).trim_end()),
        "docs/paper.md holds `compare`'s tables; regenerate them from `pfc-workbench compare`"
    );
}

/// `compare --paper` sets the paper's 32 cells beside ours, in Markdown and as JSON.
#[test]
fn compare_paper_lists_every_cell_of_the_paper_beside_ours() {
    let o = run(&["compare", "--paper"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let rows = text
        .lines()
        .filter(|l| l.starts_with("| 1 |") || l.starts_with("| 2 |"));
    assert_eq!(
        rows.count(),
        128,
        "28 numeric cells and 4 NO cells, under three readings and under the closest:\n{text}"
    );
    assert!(
        text.contains("| 1 | cycle time | PFC | unloaded | -34 % |"),
        "{text}"
    );
    assert!(text.contains("| NO |"), "{text}");
    let chapter = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/paper.md"))
        .expect("docs/paper.md");
    assert!(
        chapter.contains(text.trim_end()),
        "docs/paper.md holds `compare --paper`'s cells; regenerate them from \
         `pfc-workbench compare --paper`"
    );
    let o = run(&["compare", "--paper", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("JSON");
    assert_eq!(v[0]["cells"].as_array().map(Vec::len), Some(32), "{v}");
    assert_eq!(
        v[1]["reading"], "speed loops following their reference",
        "{v}"
    );
    let o = run(&["compare", "--paper", "--csv"]);
    assert_eq!(stdout(&o).lines().count(), 97, "a header and 3 × 32 rows");
}
