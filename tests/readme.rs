//! The README is the front door and the contract: its defaults table says what
//! AO_GetDefaultDesc gives (the one source of defaults), its C integration compiles, it stays
//! short, and it and docs/ link only to files that exist and speak of the product, not of
//! tickets.

use std::path::{Path, PathBuf};

use amd_ao::ffi::api::AO_GetDefaultDesc;
use amd_ao::ffi::desc::*;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn list<T: PartialEq + Copy>(v: &[T; 3], name: impl Fn(T) -> String) -> String {
    if v[0] == v[1] && v[1] == v[2] {
        name(v[0])
    } else {
        v.iter().map(|&x| name(x)).collect::<Vec<_>>().join(", ")
    }
}

fn process(v: i32) -> String {
    match v {
        -1 => "NONE".into(),
        0 => "DEINTERLEAVE_NONE".into(),
        f => format!("DEINTERLEAVE_{}", 1 << f),
    }
}

fn expected(d: &AO_DESC, field: &str) -> Option<String> {
    let f = |x: f32| format!("{x}");
    Some(match field {
        "m_LayerProcess" => list(&d.m_LayerProcess, process),
        "m_SampleCount" => list(&d.m_SampleCount, |v| ["LOW", "MEDIUM", "HIGH", "ULTRA"][v as usize].into()),
        "m_TapType" => list(&d.m_TapType, |v| ["FIXED", "RANDOM_CB", "RANDOM_SRV"][v as usize].into()),
        "m_RejectRadius" => list(&d.m_RejectRadius, f),
        "m_AcceptRadius" => list(&d.m_AcceptRadius, f),
        "m_RecipFadeOutDist" => list(&d.m_RecipFadeOutDist, f),
        "m_LinearIntensity" => list(&d.m_LinearIntensity, f),
        "m_NormalScale" => list(&d.m_NormalScale, f),
        "m_ViewDistanceDiscard" => list(&d.m_ViewDistanceDiscard, f),
        "m_ViewDistanceFade" => list(&d.m_ViewDistanceFade, f),
        "m_PowIntensity" => list(&d.m_PowIntensity, f),
        "m_BilateralBlurRadius" => list(&d.m_BilateralBlurRadius, |v| if v < 0 { "NONE".into() } else { format!("{}", 2 << v) }),
        "m_MultiResLayerScale" => list(&d.m_MultiResLayerScale, f),
        "m_DepthUpsampleThreshold" => list(&d.m_DepthUpsampleThreshold, f),
        "m_OutputChannelsFlag" => format!("{}", d.m_OutputChannelsFlag),
        "m_NormalOption" => ["NONE", "READ_FROM_NORMAL_SRV"][d.m_NormalOption as usize].into(),
        "m_NormalDecode" => ["AMD", "UNORM", "SIGNED"][d.m_NormalDecode as usize].into(),
        "m_FovMode" => ["AMD", "EXACT"][d.m_FovMode as usize].into(),
        "m_DepthConvention" => ["STANDARD", "REVERSED"][d.m_DepthConvention as usize].into(),
        "m_Projection" => ["PERSPECTIVE", "ORTHOGRAPHIC"][d.m_Projection as usize].into(),
        "m_WorkingPrecision" => ["AMD_FP16", "FP32", "AOFX2_FP16"][d.m_WorkingPrecision as usize].into(),
        "m_UpsampleMode" => ["POINT", "BILATERAL"][d.m_UpsampleMode as usize].into(),
        "m_Technique" => ["HDAO", "GTAO"][d.m_Technique as usize].into(),
        "m_WorldRadius" => f(d.m_WorldRadius),
        "m_Thickness" => f(d.m_Thickness),
        "m_SliceCount" => format!("{}", d.m_SliceCount),
        "m_StepsPerSlice" => format!("{}", d.m_StepsPerSlice),
        "m_FalloffRange" => f(d.m_FalloffRange),
        "m_GtaoIntensity" => f(d.m_GtaoIntensity),
        "m_GtaoPower" => f(d.m_GtaoPower),
        "m_FrameIndex" => format!("{}", d.m_FrameIndex),
        "m_DenoisePasses" => format!("{}", d.m_DenoisePasses),
        "m_HostNormalFloats" => format!("{}", d.m_HostNormalFloats),
        "m_NormalSpace" => ["LEFT_HANDED_Z_FORWARD", "RIGHT_HANDED_Z_BACKWARD"][d.m_NormalSpace as usize].into(),
        "m_ImageYDirection" => ["TOP_DOWN", "BOTTOM_UP"][d.m_ImageYDirection as usize].into(),
        "m_ProjectionCenter" => format!("{}, {}", d.m_ProjectionCenter.x, d.m_ProjectionCenter.y),
        "m_GtaoResolution" => ["FULL", "HALF", "AUTO"][d.m_GtaoResolution as usize].into(),
        "m_Camera.m_Fov" => f(d.m_Camera.m_Fov),
        "m_Camera.m_Aspect" => f(d.m_Camera.m_Aspect),
        "m_Camera.m_NearPlane" => f(d.m_Camera.m_NearPlane),
        "m_Camera.m_FarPlane" => f(d.m_Camera.m_FarPlane),
        "m_RtvOutputFormat" => format!("{:?}", d.m_RtvOutputFormat),
        "m_SrvDepthLayout" => format!("{:?}", d.m_SrvDepthLayout),
        "m_SrvNormalLayout" => format!("{:?}", d.m_SrvNormalLayout),
        "m_RtvOutputLayoutBefore" => format!("{:?}", d.m_RtvOutputLayoutBefore),
        "m_RtvOutputLayoutAfter" => format!("{:?}", d.m_RtvOutputLayoutAfter),
        _ => return None,
    })
}

#[test]
fn readme_defaults_table_matches_ao_get_default_desc() {
    let readme = read(&Path::new(ROOT).join("README.md"));
    let start = readme.find("<!-- defaults -->").expect("defaults table start marker");
    let end = readme.find("<!-- /defaults -->").expect("defaults table end marker");
    let mut d: AO_DESC = unsafe { std::mem::zeroed() };
    assert_eq!(AO_GetDefaultDesc(&mut d), AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS);
    let mut rows = 0;
    for line in readme[start..end].lines().filter(|l| l.starts_with("| m_")) {
        let cols: Vec<&str> = line.split('|').map(str::trim).collect();
        let (field, value) = (cols[1], cols[2]);
        let want = expected(&d, field).unwrap_or_else(|| panic!("README names unknown field {field}"));
        assert_eq!(value, want, "README default of {field}");
        rows += 1;
    }
    assert!(rows >= 25, "the table lists {rows} fields");
    assert!(d.m_pOpaque.is_null() && d.m_pDevice == ash::vk::Device::null() && d.m_SrvSize.x == 0);
}

#[test]
fn get_default_desc_overwrites_a_desc_holding_no_live_context_and_refuses_null() {
    let mut d: AO_DESC = unsafe { std::mem::zeroed() };
    d.m_pOpaque = 8 as *mut _; // not a live context: never dereferenced, overwritten
    assert_eq!(AO_GetDefaultDesc(&mut d), AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS);
    assert!(d.m_pOpaque.is_null() && d.m_RejectRadius[0] != 0.0, "the defaults written");
    assert_eq!(AO_GetDefaultDesc(std::ptr::null_mut()), AO_RETURN_CODE::AO_RETURN_CODE_INVALID_POINTER);
}

/// README.md and every Markdown file under docs/.
fn markdown_files() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let entries = std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
        for entry in entries {
            let path = entry.expect("a docs/ entry").path();
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|x| x == "md") {
                out.push(path);
            }
        }
    }
    let mut files = vec![Path::new(ROOT).join("README.md")];
    walk(&Path::new(ROOT).join("docs"), &mut files);
    files.sort();
    files
}

/// The lines outside fenced code blocks.
fn outside_fences(text: &str) -> Vec<&str> {
    let mut fenced = false;
    let mut lines = Vec::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
        } else if !fenced {
            lines.push(line);
        }
    }
    lines
}

/// The lines outside fenced code blocks, with inline code spans blanked (a link or a word in
/// code is an example, not prose).
fn prose_lines(text: &str) -> Vec<String> {
    outside_fences(text)
        .into_iter()
        .map(|line| line.split('`').enumerate().map(|(i, part)| if i % 2 == 0 { part } else { "``" }).collect())
        .collect()
}

/// GitHub's anchor for a heading: lower case, letters, digits, '-' and '_' kept, spaces to
/// '-', everything else dropped; a repeated heading gets -1, -2, ...
fn anchors(text: &str) -> Vec<String> {
    let mut bases: Vec<String> = Vec::new();
    let mut seen: Vec<String> = Vec::new();
    // Headings keep their code spans' text: GitHub builds the anchor from it.
    for line in outside_fences(text) {
        let hashes = line.len() - line.trim_start_matches('#').len();
        let Some(title) = line[hashes..].strip_prefix(' ').filter(|_| (1..=6).contains(&hashes)) else {
            continue;
        };
        let base: String = title
            .trim()
            .to_lowercase()
            .chars()
            .filter_map(|c| match c {
                ' ' => Some('-'),
                c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
                _ => None,
            })
            .collect();
        let repeats = bases.iter().filter(|b| **b == base).count();
        seen.push(if repeats == 0 { base.clone() } else { format!("{base}-{repeats}") });
        bases.push(base);
    }
    seen
}

/// Every `](target)` of a Markdown text, outside code.
fn link_targets(text: &str) -> Vec<String> {
    let mut targets = Vec::new();
    for line in prose_lines(text) {
        let mut rest = line.as_str();
        while let Some(at) = rest.find("](") {
            rest = &rest[at + 2..];
            let end = rest.find(')').unwrap_or(rest.len());
            targets.push(rest[..end].to_string());
            rest = &rest[end..];
        }
    }
    targets
}

#[test]
fn readme_is_at_most_400_lines() {
    let lines = read(&Path::new(ROOT).join("README.md")).lines().count();
    assert!(lines <= 400, "README.md has {lines} lines: move reference material to docs/");
}

/// "issue 5", "Issue #4", "issues 3", "issue-11": the README and docs speak of the product.
fn ticket_mentions(text: &str) -> Vec<String> {
    let lower = text.to_lowercase();
    let bytes = lower.as_bytes();
    let mut found = Vec::new();
    let mut from = 0;
    while let Some(at) = lower[from..].find("issue") {
        let start = from + at;
        from = start + 5;
        if start > 0 && bytes[start - 1].is_ascii_alphanumeric() {
            continue;
        }
        let mut i = start + 5;
        if bytes.get(i) == Some(&b's') {
            i += 1;
        }
        while matches!(bytes.get(i), Some(b' ' | b'-' | b'#')) {
            i += 1;
        }
        if bytes.get(i).is_some_and(u8::is_ascii_digit) {
            let line = lower[..start].matches('\n').count() + 1;
            found.push(format!("line {line}: {}", text.lines().nth(line - 1).unwrap_or("").trim()));
        }
    }
    found
}

#[test]
fn readme_and_docs_name_no_ticket_numbers() {
    assert_eq!(ticket_mentions("see issue 5 and Issue #4"), ["line 1: see issue 5 and Issue #4"; 2]);
    assert!(ticket_mentions("the shared loads it issues. 3 taps; tissue 5").is_empty());
    let mut bad = Vec::new();
    for file in markdown_files() {
        for m in ticket_mentions(&read(&file)) {
            bad.push(format!("{}: {m}", file.display()));
        }
    }
    assert!(bad.is_empty(), "say what the thing is, not its ticket:\n{}", bad.join("\n"));
}

#[test]
fn relative_links_in_readme_and_docs_resolve() {
    let mut checked = 0;
    let mut bad = Vec::new();
    for file in markdown_files() {
        let text = read(&file);
        for target in link_targets(&text) {
            if target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            let (path, anchor) = target.split_once('#').unwrap_or((&target, ""));
            let dest = if path.is_empty() { file.clone() } else { file.parent().expect("a folder").join(path) };
            checked += 1;
            if !dest.exists() {
                bad.push(format!("{}: {target}: no such file", file.display()));
            } else if !anchor.is_empty()
                && dest.extension().is_some_and(|x| x == "md")
                && !anchors(&read(&dest)).iter().any(|a| a == anchor)
            {
                bad.push(format!("{}: {target}: no such heading", file.display()));
            }
        }
    }
    assert!(bad.is_empty(), "broken links:\n{}", bad.join("\n"));
    assert!(checked >= 20, "only {checked} relative links found: is the link parser broken?");
}

#[test]
fn anchors_follow_github() {
    let text = "# API conventions\n### What `AO_Render` records\n```\n# not a heading\n```\n\
                ## Run 2\n## Run 2\n## Run 2\n#hashtag\n";
    assert_eq!(anchors(text), ["api-conventions", "what-ao_render-records", "run-2", "run-2-1", "run-2-2"]);
    assert_eq!(link_targets("[a](b.md) `[c](d.md)` ![e](f/g.png#x)"), ["b.md", "f/g.png#x"]);
}

/// The bad-input table is checked against `badinput --markdown` where it lives, in
/// docs/bad-inputs.md; a second copy in the README would go stale unchecked.
#[test]
fn bad_input_table_lives_in_docs() {
    let readme = read(&Path::new(ROOT).join("README.md"));
    assert!(!readme.contains("<!-- bad-inputs -->"), "the README holds a copy of the bad-input table");
    let docs = read(&Path::new(ROOT).join("docs/bad-inputs.md"));
    let start = docs.matches("\n<!-- bad-inputs -->\n").count();
    let end = docs.matches("\n<!-- /bad-inputs -->\n").count();
    assert_eq!((start, end), (1, 1), "one pair of markers in docs/bad-inputs.md");
    let (from, to) = (docs.find("<!-- bad-inputs -->"), docs.find("<!-- /bad-inputs -->"));
    let table = &docs[from.unwrap_or(0)..to.unwrap_or(0).max(from.unwrap_or(0))];
    assert!(table.lines().filter(|l| l.starts_with("| ")).count() > 100, "the table between the markers is empty");
}

/// The README's integration example is real C: it compiles as C99 against the header with
/// the flags the header itself is held to.
#[test]
fn readme_c_example_compiles() {
    let readme = read(&Path::new(ROOT).join("README.md"));
    let blocks: Vec<&str> =
        readme.split("\n```c\n").skip(1).map(|b| b.split("\n```").next().unwrap_or("")).collect();
    assert_eq!(blocks.len(), 1, "one C integration example in the README");
    for call in ["AO_GetDefaultDesc(", "AO_Initialize(", "AO_Resize(", "AO_Render(", "AO_Release("] {
        assert!(blocks[0].contains(call), "the C example never calls {call}");
    }
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let source = dir.join(format!("readme-example-{}.c", std::process::id()));
    std::fs::write(&source, blocks[0]).expect("write the example");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let out = std::process::Command::new(&cc)
        .args(["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-fsyntax-only", "-I"])
        .arg(Path::new(ROOT).join("include"))
        .arg(&source)
        .output()
        .unwrap_or_else(|e| panic!("running {cc} (a C compiler is needed, as for ctest/): {e}"));
    let _ = std::fs::remove_file(&source);
    assert!(out.status.success(), "the README's C example does not compile:\n{}", String::from_utf8_lossy(&out.stderr));
}
