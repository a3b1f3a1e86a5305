//! What `update` asks the driver to do — the work that is not a change of state: leaving,
//! opening a scene (a load that can take seconds, and be cancelled), writing a file, recording
//! the session.

/// An effect of an action, carried out by the driver (the Elm pattern: `update` changes
/// state and returns what is to be done; the driver does it).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Effect {
    /// Leave the viewer.
    Quit,
    /// Give the terminal back and stop until the shell resumes the viewer.
    Suspend,
    /// Open scene N of the file and start the viewer over on it.
    OpenScene(usize),
    /// Write the walkthrough shown to `path` (`.md` or `.tex`); `force` overwrites.
    Export { path: String, force: bool },
    /// Start, stop or report the recording of the session as a script.
    Record(RecordRequest),
}

/// What `:record` asks for.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RecordRequest {
    /// `:record start FILE` (`:record! start FILE` overwrites a file that exists).
    Start { path: String, force: bool },
    /// `:record stop`: write the file and stop.
    Stop,
    /// `:record`: say whether a recording runs, and where to.
    Status,
}
