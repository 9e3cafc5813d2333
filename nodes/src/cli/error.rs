//! How the CLI reports failure: one line on stderr and a meaningful exit code.

use std::fmt;

/// A failure of a `vsr` command.
///
/// `Input` is the user's fault (a bad flag value, a malformed file): exit code 2, as clap uses for
/// usage errors. `Runtime` is everything else (I/O, an unstable simulation): exit code 1.
#[derive(Debug)]
pub enum CliError {
    /// Bad input: the message names the problem.
    Input(String),
    /// The command failed while running.
    Runtime(anyhow::Error),
}

impl CliError {
    /// The process exit code for this error.
    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::Input(_) => 2,
            CliError::Runtime(_) => 1,
        }
    }

    /// A bad-input error from anything printable.
    pub fn input(msg: impl fmt::Display) -> Self {
        CliError::Input(msg.to_string())
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Input(m) => write!(f, "{m}"),
            // `{:#}` prints the whole context chain on one line.
            CliError::Runtime(e) => write!(f, "{e:#}"),
        }
    }
}

impl From<anyhow::Error> for CliError {
    fn from(e: anyhow::Error) -> Self {
        CliError::Runtime(e)
    }
}

impl From<std::io::Error> for CliError {
    fn from(e: std::io::Error) -> Self {
        CliError::Runtime(e.into())
    }
}

/// Result of a CLI command.
pub type CliResult<T = ()> = Result<T, CliError>;

/// A clap parse error on one line, without the `error: ` prefix: the message and what it lists (the
/// missing arguments, a `tip:`), up to the usage line.
pub fn clap_one_line(e: &clap::Error) -> String {
    let text = e.render().to_string();
    let parts: Vec<&str> = text
        .lines()
        .map(str::trim)
        .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
        .filter(|l| !l.is_empty())
        .collect();
    let line = parts.join(" ");
    let line = line.trim_start_matches("error: ");
    if line.is_empty() {
        "invalid arguments".to_string()
    } else {
        line.to_string()
    }
}

/// Parses the words of a command that parses its own arguments (`vsr call`, `vsr bag`): `None`
/// when clap printed the help or version (the command is done), a usage error as
/// [`CliError::Input`] on one line prefixed by `prog` without its `vsr `.
pub fn parse_words<P: clap::Parser>(
    prog: &str,
    words: impl IntoIterator<Item = String>,
) -> Result<Option<P>, CliError> {
    match P::try_parse_from(std::iter::once(prog.to_string()).chain(words)) {
        Ok(p) => Ok(Some(p)),
        Err(e) => match e.kind() {
            clap::error::ErrorKind::DisplayHelp
            | clap::error::ErrorKind::DisplayVersion
            | clap::error::ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
                print!("{e}");
                Ok(None)
            }
            _ => Err(CliError::input(format!(
                "{}: {}",
                prog.trim_start_matches("vsr "),
                clap_one_line(&e)
            ))),
        },
    }
}
