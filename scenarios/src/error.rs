//! Errors of scenario loading: always the file, and where known the line and field.

/// A scenario (or scenario data file) that cannot be used, with where and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}", self.render())]
pub struct ScenarioError {
    /// The file concerned.
    pub file: String,
    /// 1-based line, when known.
    pub line: Option<usize>,
    /// The field (a TOML path such as `objects[2].size_m[1]`), when known.
    pub field: Option<String>,
    /// What is wrong.
    pub message: String,
}

impl ScenarioError {
    /// A new error.
    pub fn new(file: &str, line: Option<usize>, field: Option<&str>, message: impl Into<String>) -> Self {
        Self {
            file: file.to_string(),
            line,
            field: field.map(str::to_string),
            message: message.into(),
        }
    }

    fn render(&self) -> String {
        let mut s = self.file.clone();
        if let Some(line) = self.line {
            s.push_str(&format!(":{line}"));
        }
        s.push_str(": ");
        if let Some(field) = &self.field {
            s.push_str(&format!("field {field}: "));
        }
        s.push_str(&self.message);
        s
    }
}
