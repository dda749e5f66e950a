//! A preset as a TOML table, for the values read and written by key.

/// The value at a dotted `path` of `tree`, if present.
pub(super) fn leaf<'a>(tree: &'a toml::Table, path: &str) -> Option<&'a toml::Value> {
    let (sections, name) = match path.rsplit_once('.') {
        Some((sections, name)) => (Some(sections), name),
        None => (None, path),
    };
    let mut table = tree;
    for part in sections.into_iter().flat_map(|s| s.split('.')) {
        table = table.get(part)?.as_table()?;
    }
    table.get(name)
}

/// Removes the value at a dotted `path` of `tree`, if present, and the
/// sections it leaves empty (an optional section such as `[driver]` is then
/// absent, not empty).
pub(super) fn remove_leaf(tree: &mut toml::Table, path: &str) {
    match path.split_once('.') {
        None => {
            tree.remove(path);
        }
        Some((section, rest)) => {
            if let Some(toml::Value::Table(table)) = tree.get_mut(section) {
                remove_leaf(table, rest);
                if table.is_empty() {
                    tree.remove(section);
                }
            }
        }
    }
}

/// Sets the value at a dotted `path` of `tree`, creating the sections on
/// the way (a key whose section is absent: an optional value).
pub(super) fn set_leaf(tree: &mut toml::Table, path: &str, value: toml::Value) {
    let mut parts: Vec<&str> = path.split('.').collect();
    let name = parts.pop().unwrap_or(path);
    let mut table = tree;
    for part in parts {
        let entry = table
            .entry(part.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        if !entry.is_table() {
            *entry = toml::Value::Table(toml::Table::new());
        }
        table = entry.as_table_mut().expect("made a table above");
    }
    table.insert(name.to_string(), value);
}
