//! The real binary in a pseudo-terminal (SPEC §7): raw mode, the alternate screen and mouse
//! capture are undone after `q`, after a panic, after SIGTERM, SIGINT and SIGHUP; when the
//! pty goes away the process exits promptly instead of spinning; a burst of 1,000 keys and a
//! storm of resizes leave it responsive and drawing the frame `trisect script` draws at the
//! final size.
//!
//! The child is a session leader with the pty as its controlling terminal, as under a real
//! terminal or sshd. What it writes is fed to a small screen model (cursor moves, clears and
//! printable characters are all ratatui's crossterm backend uses). Timeouts are failure bounds
//! only.
#![cfg(unix)]

use std::io::Read;
use std::os::fd::{AsRawFd, FromRawFd, OwnedFd, RawFd};
use std::os::unix::process::CommandExt;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// How long anything may take before the test gives up.
const BOUND: Duration = Duration::from_secs(10);

const ENTER_ALT: &[u8] = b"\x1b[?1049h";
const LEAVE_ALT: &[u8] = b"\x1b[?1049l";
const MOUSE_ON: &[u8] = b"\x1b[?1000h";
const MOUSE_OFF: &[u8] = b"\x1b[?1000l";
const CURSOR_HIDE: &[u8] = b"\x1b[?25l";
const CURSOR_SHOW: &[u8] = b"\x1b[?25h";

fn scene() -> String {
    format!("{}/scenes/assignment.gltf", env!("CARGO_MANIFEST_DIR"))
}

/// A grid of characters driven by the bytes a program writes to its terminal.
struct Screen {
    cells: Vec<Vec<char>>,
    row: usize,
    col: usize,
    /// The largest (row, column), 1-based, written to since the last full clear.
    extent: (usize, usize),
    pending: Vec<u8>,
    /// Cursor-position queries (`ESC [ 6 n`) seen, which the harness answers as a terminal.
    queries: usize,
    /// Background-colour (OSC 11) and device-attributes (DA1) queries seen, in order.
    reports: Vec<Report>,
}

/// A query the harness answers after the screen has read it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Report {
    Background,
    Attributes,
}

impl Screen {
    const ROWS: usize = 200;
    const COLS: usize = 400;

    fn new() -> Screen {
        Screen {
            cells: vec![vec![' '; Screen::COLS]; Screen::ROWS],
            row: 0,
            col: 0,
            extent: (0, 0),
            pending: Vec::new(),
            queries: 0,
            reports: Vec::new(),
        }
    }

    fn clear(&mut self) {
        for r in &mut self.cells {
            r.fill(' ');
        }
        self.extent = (0, 0);
    }

    fn put(&mut self, c: char) {
        if self.row < Screen::ROWS && self.col < Screen::COLS {
            self.cells[self.row][self.col] = c;
            self.extent = (self.extent.0.max(self.row + 1), self.extent.1.max(self.col + 1));
        }
        self.col += 1;
    }

    /// Feeds bytes; an incomplete sequence at the end waits for the next call.
    fn feed(&mut self, bytes: &[u8]) {
        self.pending.extend_from_slice(bytes);
        let buf = std::mem::take(&mut self.pending);
        let mut i = 0;
        while i < buf.len() {
            match self.step(&buf[i..]) {
                Some(n) => i += n,
                None => break,
            }
        }
        self.pending = buf[i..].to_vec();
    }

    /// Interprets one character or sequence at the start of `b`; `None` if it is incomplete.
    fn step(&mut self, b: &[u8]) -> Option<usize> {
        match b[0] {
            0x1b => {
                let kind = *b.get(1)?;
                match kind {
                    b'[' => {
                        let end = b[2..].iter().position(|&c| (0x40..=0x7e).contains(&c))? + 2;
                        self.csi(&b[2..end], b[end]);
                        Some(end + 1)
                    }
                    b']' => {
                        // OSC, ended by BEL or ESC \.
                        let end = b.iter().position(|&c| c == 0x07)?;
                        if b[..end].starts_with(b"\x1b]11;?") {
                            self.reports.push(Report::Background);
                        }
                        Some(end + 1)
                    }
                    _ => Some(2),
                }
            }
            b'\r' => {
                self.col = 0;
                Some(1)
            }
            b'\n' => {
                self.row += 1;
                Some(1)
            }
            0x08 => {
                self.col = self.col.saturating_sub(1);
                Some(1)
            }
            c if c < 0x20 || c == 0x7f => Some(1),
            c => {
                let len = match c {
                    0xc0..=0xdf => 2,
                    0xe0..=0xef => 3,
                    0xf0..=0xf7 => 4,
                    _ => 1,
                };
                let s = std::str::from_utf8(b.get(..len)?).unwrap_or("\u{fffd}");
                self.put(s.chars().next().unwrap_or('\u{fffd}'));
                Some(len)
            }
        }
    }

    fn csi(&mut self, params: &[u8], f: u8) {
        let text = String::from_utf8_lossy(params);
        if text.starts_with('?') {
            return; // private modes: looked for in the raw bytes
        }
        let nums: Vec<usize> = text.split(';').map(|p| p.parse().unwrap_or(0)).collect();
        let n = |k: usize, default: usize| nums.get(k).copied().filter(|&v| v > 0).unwrap_or(default);
        match f {
            b'H' | b'f' => {
                self.row = n(0, 1) - 1;
                self.col = n(1, 1) - 1;
            }
            b'A' => self.row = self.row.saturating_sub(n(0, 1)),
            b'B' => self.row += n(0, 1),
            b'C' => self.col += n(0, 1),
            b'D' => self.col = self.col.saturating_sub(n(0, 1)),
            b'G' => self.col = n(0, 1) - 1,
            b'J' if nums.first() == Some(&2) || nums.first() == Some(&3) => self.clear(),
            b'n' if nums.first() == Some(&6) => self.queries += 1,
            b'c' if text.is_empty() || text == "0" => self.reports.push(Report::Attributes),
            b'K' if self.row < Screen::ROWS => {
                let from = self.col.min(Screen::COLS);
                self.cells[self.row][from..].fill(' ');
            }
            _ => {}
        }
    }

    /// The top-left `rows` × `cols`, one string per row, trailing spaces trimmed.
    fn text(&self, rows: usize, cols: usize) -> Vec<String> {
        self.cells[..rows]
            .iter()
            .map(|r| r[..cols].iter().collect::<String>().trim_end().to_string())
            .collect()
    }
}

/// The frame `trisect script` draws for `keys` at `cols`×`rows` (256 colours, as the pty's
/// TERM asks), one string per row.
fn expected_frame(keys: &str, cols: u16, rows: u16) -> Vec<String> {
    let out = Command::new(env!("CARGO_BIN_EXE_trisect"))
        .args(["script", &scene(), "--color", "256", "--size", &format!("{cols}x{rows}"), "--keys", keys])
        .args(["--format", "ansi"])
        .output()
        .expect("run trisect script");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let mut lines = screen_glyphs(&String::from_utf8(out.stdout).unwrap());
    lines.resize(rows as usize, String::new());
    lines
}

/// The characters of an ANSI frame, its SGR escapes dropped, one string per row: the glyphs a
/// terminal shows (`--format text` shows the viewport's classes instead).
fn screen_glyphs(ansi: &str) -> Vec<String> {
    let mut rows = Vec::new();
    for line in ansi.lines() {
        let mut row = String::new();
        let mut chars = line.chars();
        while let Some(c) = chars.next() {
            if c == '\x1b' {
                for d in chars.by_ref() {
                    if d == 'm' {
                        break;
                    }
                }
            } else {
                row.push(c);
            }
        }
        rows.push(row.trim_end().to_string());
    }
    rows
}

/// Does the screen show `want`? The interactive status line adds the query time at its end,
/// so that row (the one with "triangle") only has to start with the expected text. In the
/// viewport (left of the panel's border, or whole rows without one) the half blocks, full
/// blocks and spaces are compared as one kind: the viewer writes a cell of one colour as a
/// space or `█` and a half block either way round, whichever costs fewer bytes (`src/wire.rs`,
/// whose model-terminal test checks the colours); the text is compared exactly.
fn shows(got: &[String], want: &[String]) -> bool {
    let viewport = |row: &str, width: Option<usize>| -> String {
        row.chars()
            .enumerate()
            .map(|(i, c)| if width.is_none_or(|w| i < w) && matches!(c, '▀' | '▄' | '█') { ' ' } else { c })
            .collect::<String>()
            .trim_end()
            .to_string()
    };
    let n = want.len();
    got.len() == n
        && got.iter().zip(want).enumerate().all(|(i, (g, w))| {
            let (g, w) = if i + 2 < n {
                let width = w.chars().position(|c| c == '│');
                (viewport(g, width), viewport(w, width))
            } else {
                (g.clone(), w.clone())
            };
            if w.contains(" triangle") { g.starts_with(w.as_str()) } else { g == w }
        })
}

/// A new pty pair, both ends close-on-exec from the start: the tests run in parallel
/// threads, and a master fd inherited by another test's child would keep this pty open after
/// the test closes it. The master is non-blocking, so that reads can be polled.
fn open_pty(size: (u16, u16)) -> (OwnedFd, OwnedFd) {
    let err = || std::io::Error::last_os_error();
    // SAFETY: plain libc calls on fds this function owns; ptsname_r writes a NUL-terminated
    // name into the buffer it is given.
    unsafe {
        let m = libc::posix_openpt(libc::O_RDWR | libc::O_NOCTTY | libc::O_CLOEXEC | libc::O_NONBLOCK);
        assert!(m >= 0, "posix_openpt: {}", err());
        let master = OwnedFd::from_raw_fd(m);
        assert!(libc::grantpt(m) == 0 && libc::unlockpt(m) == 0, "grantpt/unlockpt: {}", err());
        let mut name = [0 as libc::c_char; 128];
        assert_eq!(libc::ptsname_r(m, name.as_mut_ptr(), name.len()), 0, "ptsname_r: {}", err());
        let s = libc::open(name.as_ptr(), libc::O_RDWR | libc::O_NOCTTY | libc::O_CLOEXEC);
        assert!(s >= 0, "open the pty's terminal side: {}", err());
        let slave = OwnedFd::from_raw_fd(s);
        let ws = winsize(size.0, size.1);
        assert_eq!(libc::ioctl(m, libc::TIOCSWINSZ, &ws), 0, "TIOCSWINSZ: {}", err());
        (master, slave)
    }
}

fn winsize(cols: u16, rows: u16) -> libc::winsize {
    libc::winsize { ws_row: rows, ws_col: cols, ws_xpixel: 0, ws_ypixel: 0 }
}

fn termios(fd: RawFd) -> libc::termios {
    // SAFETY: tcgetattr fills the struct it is given; the fd is a terminal we hold open.
    unsafe {
        let mut t: libc::termios = std::mem::zeroed();
        assert_eq!(libc::tcgetattr(fd, &mut t), 0, "tcgetattr: {}", std::io::Error::last_os_error());
        t
    }
}

fn cooked(t: &libc::termios) -> bool {
    t.c_lflag & (libc::ICANON | libc::ECHO | libc::ISIG) == (libc::ICANON | libc::ECHO | libc::ISIG)
}

/// The binary running in a fresh pty.
struct Pty {
    master: Option<OwnedFd>,
    /// The parent's copy of the terminal side, to read its modes after the child is gone.
    slave: OwnedFd,
    child: Child,
    output: Vec<u8>,
    screen: Screen,
    size: (u16, u16),
    /// Cursor-position queries answered.
    answered: usize,
    /// The background colour the harness reports when asked (OSC 11); none: it does not
    /// know the query, as some terminals do not.
    background: Option<&'static str>,
    /// A slow link between the pty and the screen (as sshd and the network are): bytes read
    /// from the pty wait here until [`Pty::deliver`] passes them on.
    link: Option<std::collections::VecDeque<u8>>,
}

impl Pty {
    /// The viewer on a new pty that is its controlling terminal, as in a terminal or sshd.
    fn spawn(size: (u16, u16), env: &[(&str, &str)]) -> Pty {
        Pty::spawn_with(size, env, true)
    }

    /// With `controlling` false the pty is only the viewer's stdin and stdout: closing it
    /// sends no SIGHUP, and only the failing reads can end the process.
    fn spawn_with(size: (u16, u16), env: &[(&str, &str)], controlling: bool) -> Pty {
        Pty::spawn_args(size, env, controlling, &[scene()])
    }

    /// The viewer with these arguments.
    fn spawn_args(size: (u16, u16), env: &[(&str, &str)], controlling: bool, args: &[String]) -> Pty {
        Pty::spawn_program(size, env, controlling, env!("CARGO_BIN_EXE_trisect"), args)
    }

    /// A program (the viewer, or a shell that runs it) with these arguments.
    fn spawn_program(
        size: (u16, u16),
        env: &[(&str, &str)],
        controlling: bool,
        program: &str,
        args: &[String],
    ) -> Pty {
        let (master, slave) = open_pty(size);
        assert!(cooked(&termios(slave.as_raw_fd())), "a new pty starts cooked");
        let mut cmd = Command::new(program);
        cmd.args(args)
            .stdin(Stdio::from(slave.try_clone().unwrap()))
            .stdout(Stdio::from(slave.try_clone().unwrap()))
            .stderr(Stdio::piped())
            .env("TERM", "xterm-256color")
            .env_remove("COLORTERM")
            .env_remove("NO_COLOR")
            .env_remove("TRISECT_DEBUG_PANIC")
            // The user's config stays out of the tests (those that want one say so).
            .env_remove("TRISECT_CONFIG")
            .env("XDG_CONFIG_HOME", "/nonexistent/trisect-tests");
        for (k, v) in env {
            cmd.env(k, v);
        }
        if program != env!("CARGO_BIN_EXE_trisect") {
            // A shell: its job control needs every standard stream on the terminal.
            cmd.stderr(Stdio::from(slave.try_clone().unwrap()));
        }
        // SAFETY: only async-signal-safe calls between fork and exec.
        unsafe {
            cmd.pre_exec(move || {
                if libc::setsid() < 0 || (controlling && libc::ioctl(0, libc::TIOCSCTTY, 0) < 0) {
                    return Err(std::io::Error::last_os_error());
                }
                Ok(())
            });
        }
        let child = cmd.spawn().expect("spawn trisect");
        Pty {
            master: Some(master),
            slave,
            child,
            output: Vec::new(),
            screen: Screen::new(),
            size,
            answered: 0,
            link: None,
            background: None,
        }
    }

    fn master_fd(&self) -> RawFd {
        self.master.as_ref().expect("the pty is open").as_raw_fd()
    }

    /// Reads whatever the child wrote, waiting up to `wait` for the first bytes.
    fn pump(&mut self, wait: Duration) {
        self.pump_at_most(wait, usize::MAX);
    }

    /// [`Pty::pump`] reading at most `limit` bytes (a slow link), answering the child's
    /// cursor-position queries as a terminal does once it has read them. Returns the bytes
    /// read.
    fn pump_at_most(&mut self, wait: Duration, limit: usize) -> usize {
        let Some(master) = &self.master else { return 0 };
        let fd = master.as_raw_fd();
        let mut pfd = libc::pollfd { fd, events: libc::POLLIN, revents: 0 };
        // SAFETY: one valid pollfd.
        let ready = unsafe { libc::poll(&mut pfd, 1, wait.as_millis() as libc::c_int) };
        if ready <= 0 {
            return 0;
        }
        let mut buf = [0u8; 65536];
        let mut read = 0;
        while read < limit {
            let want = buf.len().min(limit - read);
            // SAFETY: reads into a buffer of at least the given length.
            let n = unsafe { libc::read(fd, buf.as_mut_ptr().cast(), want) };
            if n <= 0 {
                break;
            }
            let n = n as usize;
            read += n;
            match &mut self.link {
                Some(link) => link.extend(&buf[..n]),
                None => {
                    self.output.extend_from_slice(&buf[..n]);
                    self.screen.feed(&buf[..n]);
                }
            }
        }
        self.answer();
        read
    }

    /// Passes up to `n` bytes from the slow link to the screen; returns how many.
    fn deliver(&mut self, n: usize) -> usize {
        let Some(link) = &mut self.link else { return 0 };
        let bytes: Vec<u8> = link.drain(..n.min(link.len())).collect();
        self.output.extend_from_slice(&bytes);
        self.screen.feed(&bytes);
        self.answer();
        bytes.len()
    }

    /// Answers the cursor-position queries the screen has seen, as a terminal does.
    fn answer(&mut self) {
        let Some(master) = &self.master else { return };
        let fd = master.as_raw_fd();
        for report in std::mem::take(&mut self.screen.reports) {
            let reply = match (report, self.background) {
                (Report::Background, Some(rgb)) => format!("\x1b]11;{rgb}\x1b\\"),
                (Report::Background, None) => continue,
                (Report::Attributes, _) => "\x1b[?62;22c".to_string(),
            };
            // SAFETY: writes from a valid slice.
            unsafe { libc::write(fd, reply.as_ptr().cast(), reply.len()) };
        }
        while self.answered < self.screen.queries {
            self.answered += 1;
            let reply = format!("\x1b[{};{}R", self.screen.row + 1, self.screen.col + 1);
            // SAFETY: writes from a valid slice; a reply the child no longer reads is lost.
            unsafe { libc::write(fd, reply.as_ptr().cast(), reply.len()) };
        }
    }

    fn write(&mut self, bytes: &[u8]) {
        let mut at = 0;
        let deadline = Instant::now() + BOUND;
        while at < bytes.len() {
            // SAFETY: writes from a valid slice.
            let n = unsafe { libc::write(self.master_fd(), bytes[at..].as_ptr().cast(), bytes.len() - at) };
            if n > 0 {
                at += n as usize;
            } else {
                assert!(Instant::now() < deadline, "the child stopped reading its input");
                self.pump(Duration::from_millis(10));
            }
        }
    }

    /// Pumps until the screen shows `want` (see [`shows`]), failing with both after [`BOUND`].
    fn wait_for_frame(&mut self, want: &[String], what: &str) {
        let deadline = Instant::now() + BOUND;
        loop {
            self.pump(Duration::from_millis(20));
            let got = self.screen.text(want.len(), self.size.0 as usize);
            if shows(&got, want) {
                return;
            }
            if Instant::now() > deadline {
                panic!(
                    "{what}: the screen never showed the expected frame\n--- expected\n{}\n--- got\n{}",
                    want.join("\n"),
                    got.join("\n")
                );
            }
            if let Ok(Some(st)) = self.child.try_wait() {
                panic!("{what}: the viewer exited ({st}) before drawing the expected frame");
            }
        }
    }

    /// Pumps until the bytes read contain `text`.
    fn wait_for_bytes(&mut self, text: &[u8], what: &str) {
        let deadline = Instant::now() + BOUND;
        while find(&self.output, text).is_none() {
            assert!(Instant::now() < deadline, "{what}: {:?} never came", String::from_utf8_lossy(text));
            self.pump(Duration::from_millis(20));
        }
    }

    /// Pumps until some row of the screen contains `text`; the time it took.
    fn wait_for_text(&mut self, text: &str, what: &str) -> Duration {
        let start = Instant::now();
        loop {
            self.pump(Duration::from_millis(5));
            let rows = self.screen.text(self.size.1 as usize, self.size.0 as usize);
            if rows.iter().any(|r| r.contains(text)) {
                return start.elapsed();
            }
            if start.elapsed() > BOUND {
                panic!("{what}: '{text}' never appeared\n{}", rows.join("\n"));
            }
        }
    }

    /// Waits until the viewer is up: the first frame drawn with mouse capture on.
    fn wait_until_up(&mut self) {
        let want = expected_frame("", self.size.0, self.size.1);
        self.wait_for_frame(&want, "start");
        assert!(find(&self.output, ENTER_ALT).is_some() && find(&self.output, MOUSE_ON).is_some());
        assert!(!cooked(&termios(self.slave.as_raw_fd())), "the viewer runs in raw mode");
    }

    fn resize(&mut self, cols: u16, rows: u16) {
        let ws = winsize(cols, rows);
        // SAFETY: TIOCSWINSZ reads one winsize; kill sends a signal to our own child.
        unsafe {
            assert_eq!(libc::ioctl(self.master_fd(), libc::TIOCSWINSZ, &ws), 0);
            libc::kill(self.child.id() as libc::pid_t, libc::SIGWINCH);
        }
        self.size = (cols, rows);
    }

    fn signal(&self, sig: libc::c_int) {
        // SAFETY: sends a signal to our own child.
        assert_eq!(unsafe { libc::kill(self.child.id() as libc::pid_t, sig) }, 0);
    }

    /// Waits (pumping output) for the child to exit; kills it and fails after `bound`.
    /// Returns its exit code (128 + N for a signal) and the CPU time it used.
    /// `q`, then the exit, which must be 0; the CPU time the child used.
    fn quit(&mut self, what: &str) -> Duration {
        self.write(b"q");
        let (code, cpu) = self.wait_exit(BOUND, what);
        assert_eq!(code, 0, "{what}: {}", self.stderr());
        cpu
    }

    fn wait_exit(&mut self, bound: Duration, what: &str) -> (i32, Duration) {
        let deadline = Instant::now() + bound;
        let pid = self.child.id() as libc::pid_t;
        loop {
            let mut status = 0;
            // SAFETY: wait4 on our own child, filling a zeroed rusage.
            let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
            let r = unsafe { libc::wait4(pid, &mut status, libc::WNOHANG, &mut usage) };
            if r == pid {
                self.pump(Duration::ZERO);
                let tv = |t: libc::timeval| Duration::new(t.tv_sec as u64, t.tv_usec as u32 * 1000);
                let cpu = tv(usage.ru_utime) + tv(usage.ru_stime);
                let code = if libc::WIFEXITED(status) {
                    libc::WEXITSTATUS(status)
                } else {
                    128 + libc::WTERMSIG(status)
                };
                return (code, cpu);
            }
            if Instant::now() > deadline {
                let _ = self.child.kill();
                let _ = self.child.wait();
                panic!("{what}: the viewer did not exit within {bound:?}");
            }
            self.pump(Duration::from_millis(10));
        }
    }

    fn stderr(&mut self) -> String {
        let mut s = String::new();
        if let Some(mut e) = self.child.stderr.take() {
            let _ = e.read_to_string(&mut s);
        }
        s
    }

    /// After the child exited: every mode it turned on was turned off again, and the tty is
    /// back in cooked mode.
    fn assert_restored(&mut self, what: &str) {
        let out = &self.output;
        let after = |on: &[u8], off: &[u8]| match (rfind(out, on), rfind(out, off)) {
            (Some(a), Some(b)) => b > a,
            _ => false,
        };
        assert!(after(ENTER_ALT, LEAVE_ALT), "{what}: the alternate screen was not left");
        assert!(after(MOUSE_ON, MOUSE_OFF), "{what}: mouse capture was not turned off");
        let hidden = find(out, CURSOR_HIDE).is_some();
        assert!(!hidden || after(CURSOR_HIDE, CURSOR_SHOW), "{what}: the cursor was not shown again");
        let t = termios(self.slave.as_raw_fd());
        assert!(cooked(&t), "{what}: the terminal is still raw (c_lflag {:#o})", t.c_lflag);
    }
}

impl Drop for Pty {
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).position(|w| w == needle)
}

fn rfind(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).rposition(|w| w == needle)
}

#[test]
fn q_restores_the_terminal() {
    let mut p = Pty::spawn((100, 30), &[]);
    p.wait_until_up();
    p.quit("q");
    p.assert_restored("q");
}

#[test]
fn a_panic_restores_the_terminal() {
    let mut p = Pty::spawn((100, 30), &[("TRISECT_DEBUG_PANIC", "1")]);
    let (code, _) = p.wait_exit(BOUND, "panic");
    let err = p.stderr();
    assert_eq!(code, 101, "{err}");
    assert!(err.contains("debug panic requested"), "{err}");
    assert!(find(&p.output, CURSOR_HIDE).is_some(), "the panic comes after a first frame");
    p.assert_restored("panic");
}

#[test]
fn signals_restore_the_terminal() {
    for (sig, name) in [(libc::SIGTERM, "SIGTERM"), (libc::SIGINT, "SIGINT"), (libc::SIGHUP, "SIGHUP")] {
        let mut p = Pty::spawn((100, 30), &[]);
        p.wait_until_up();
        p.signal(sig);
        let (code, _) = p.wait_exit(BOUND, name);
        assert_eq!(code, 128 + sig, "{name}: {}", p.stderr());
        p.assert_restored(name);
    }
}

/// The terminal disappears (an SSH connection drops): the process exits within a second and
/// has not been busy. (Its modes cannot be read back: a hung-up tty answers EIO.)
#[test]
fn closing_the_pty_ends_the_process() {
    let mut p = Pty::spawn((100, 30), &[]);
    p.wait_until_up();
    p.master = None;
    let (code, cpu) = p.wait_exit(Duration::from_secs(1), "pty closed");
    assert_ne!(code, 0, "a lost terminal is not a clean quit");
    assert!(cpu < Duration::from_secs(1), "the viewer used {cpu:?} of CPU: it was spinning");
}

/// The same when the pty is not the controlling terminal, so no SIGHUP comes: the reads
/// fail, and the viewer must stop on that rather than retry forever (crossterm's default
/// input source did, at 100% CPU).
#[test]
fn losing_a_terminal_without_sighup_ends_the_process() {
    let mut p = Pty::spawn_with((100, 30), &[], false);
    p.wait_until_up();
    p.master = None;
    let (code, cpu) = p.wait_exit(Duration::from_secs(1), "pty closed, no SIGHUP");
    assert_ne!(code, 0, "a lost terminal is not a clean quit");
    assert!(cpu < Duration::from_secs(1), "the viewer used {cpu:?} of CPU: it was spinning");
    let err = p.stderr();
    assert!(err.is_empty() || (err.starts_with("trisect: ") && err.lines().count() == 1), "{err}");
}

/// 1,000 keys written at once are all applied (the frame equals the script's for the same
/// keys) and `q` after them quits promptly.
#[test]
fn a_burst_of_a_thousand_keys() {
    let mut p = Pty::spawn((100, 30), &[]);
    p.wait_until_up();
    let keys: String = "xxyhlkzZjX".repeat(100);
    assert_eq!(keys.len(), 1000);
    p.write(keys.as_bytes());
    let want = expected_frame(&keys, 100, 30);
    p.wait_for_frame(&want, "after 1,000 keys");
    assert_eq!(p.screen.extent, (30, 100), "the frame fills the terminal, no more");
    p.quit("q after the burst");
    p.assert_restored("burst");
}

/// The same with escape sequences: 1,000 arrow keys (3 bytes each, so reads split them)
/// mixed with letters. A sequence cut at a read boundary must not turn into `<Esc>`, which
/// would quit.
#[test]
fn a_burst_of_a_thousand_arrow_keys() {
    let mut p = Pty::spawn((100, 30), &[]);
    p.wait_until_up();
    let (mut bytes, mut script) = (Vec::new(), String::new());
    for k in 0..1000 {
        let (b, s): (&[u8], &str) = match k % 5 {
            0 => (b"\x1b[C", "<Right>"),
            1 => (b"\x1b[A", "<Up>"),
            2 => (b"\x1b[D", "<Left>"),
            3 => (b"\x1b[B", "<Down>"),
            _ => (b"l", "l"),
        };
        bytes.extend_from_slice(b);
        script.push_str(s);
    }
    p.write(&bytes);
    let want = expected_frame(&script, 100, 30);
    p.wait_for_frame(&want, "after 1,000 arrow keys");
    p.quit("q after the arrows");
    p.assert_restored("arrows");
}

/// Resizes in quick succession, growing and shrinking: the viewer ends up drawing exactly the
/// final size, and still answers keys.
#[test]
fn a_resize_storm_ends_at_the_final_size() {
    let mut p = Pty::spawn((100, 30), &[]);
    p.wait_until_up();
    for (c, r) in [(80, 24), (160, 48), (40, 12), (120, 40), (81, 25), (200, 60), (90, 28)] {
        p.resize(c, r);
        p.pump(Duration::from_millis(5));
    }
    let want = expected_frame("", 90, 28);
    p.wait_for_frame(&want, "after the resizes");
    assert_eq!(p.screen.extent, (28, 90), "the frame fills the terminal, no more");
    // Still responsive, at the new size.
    p.write(b"hh");
    p.wait_for_frame(&expected_frame("hh", 90, 28), "keys after the resizes");
    p.quit("q after the resizes");
    p.assert_restored("resizes");
}

/// What goes over the wire (SPEC: over SSH a nudge sends a few KiB at most, nothing is sent
/// while idle): at 200×60 in true colour, an idle second sends no byte and uses almost no
/// CPU, turning the ray sends at most 8 KiB, and the idle viewer is quiet again afterwards.
#[test]
fn idle_sends_nothing_and_a_nudge_a_few_kib() {
    let mut p = Pty::spawn((200, 60), &[("COLORTERM", "truecolor")]);
    p.wait_until_up();
    // Let the first frame settle, then listen for a second.
    let quiet = |p: &mut Pty, d: Duration| {
        let end = Instant::now() + d;
        let before = p.output.len();
        while Instant::now() < end {
            p.pump(Duration::from_millis(50));
        }
        p.output.len() - before
    };
    quiet(&mut p, Duration::from_millis(300));
    assert_eq!(quiet(&mut p, Duration::from_secs(1)), 0, "the idle viewer wrote to the terminal");
    for (key, what) in [(&b"\x1b[D"[..], "<Left>"), (b"\x1b[A", "<Up>"), (b"x", "x")] {
        let before = p.output.len();
        p.write(key);
        quiet(&mut p, Duration::from_millis(400));
        let sent = p.output.len() - before;
        assert!(sent > 0 && sent <= 8 << 10, "{what} sent {sent} bytes");
    }
    assert_eq!(quiet(&mut p, Duration::from_secs(1)), 0, "idle after the keys");
    let cpu = p.quit("q");
    // Start, three keys and about 3 s of idling: far below a spinning loop's second.
    assert!(cpu < Duration::from_millis(1500), "the viewer used {cpu:?} of CPU");
}

/// Over a slow link the screen never falls behind the keys (#14). Between the pty and the
/// screen sits a link of 16 KB/s that reads the pty at once (as sshd does, so the viewer's
/// writes never block): 30 orbit keys typed 30 ms apart (key repeat) cost a few frames' worth
/// of bytes, not 30 frames, and the screen ends on the state after the last key. The viewer
/// waits for the terminal's answer to a cursor-position query before each frame (the harness
/// answers once the link has delivered everything before the query), so the keys typed
/// meanwhile are drawn together.
#[test]
fn a_slow_link_gets_the_newest_frame_not_every_frame() {
    let mut p = Pty::spawn((200, 60), &[("COLORTERM", "truecolor")]);
    p.wait_until_up();
    let settle = |p: &mut Pty| {
        let mut quiet_since = Instant::now();
        let deadline = Instant::now() + BOUND;
        while quiet_since.elapsed() < Duration::from_millis(400) && Instant::now() < deadline {
            if p.pump_at_most(Duration::from_millis(20), usize::MAX) > 0 {
                quiet_since = Instant::now();
            }
        }
    };
    settle(&mut p);
    let before = p.output.len();
    p.write(b"h");
    settle(&mut p);
    let frame = p.output.len() - before;
    assert!(frame > 2000, "an orbit key redraws the viewport ({frame} bytes)");
    p.link = Some(Default::default());
    let start = p.output.len();
    let began = Instant::now();
    let (mut typed, mut quiet_since) = (0, Instant::now());
    // 16 KB/s: 160 bytes every 10 ms.
    while typed < 30 || quiet_since.elapsed() < Duration::from_millis(600) {
        assert!(began.elapsed() < BOUND * 3, "the burst never finished drawing");
        if typed < 30 && began.elapsed() >= Duration::from_millis(30) * typed {
            p.write(b"l");
            typed += 1;
        }
        p.pump_at_most(Duration::ZERO, usize::MAX);
        if p.deliver(160) > 0 {
            quiet_since = Instant::now();
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let sent = p.output.len() - start;
    eprintln!("30 keys over a 16 KB/s link: {sent} bytes, {:.1} frames' worth", sent as f64 / frame as f64);
    assert!(sent <= 6 * frame, "30 keys sent {sent} bytes, {} frames' worth", sent / frame);
    p.link = None;
    let want = expected_frame(&format!("h{}", "l".repeat(30)), 200, 60);
    p.wait_for_frame(&want, "after the burst");
    p.quit("q");
}

/// Esc never quits (as in helix, gitui, htop): at the top level it says how to quit, and the
/// viewer goes on; `q` quits (#14).
#[test]
fn esc_never_quits() {
    let mut p = Pty::spawn((100, 30), &[]);
    p.wait_until_up();
    p.write(b"\x1b");
    p.wait_for_text("q or Ctrl-C quits", "Esc at the top level");
    p.pump(Duration::from_millis(300));
    assert!(p.child.try_wait().unwrap().is_none(), "Esc ended the viewer");
    p.quit("q");
    p.assert_restored("q after Esc");
}

/// Ctrl-Z suspends: under a shell with job control the viewer stops with the terminal
/// restored (cooked, the alternate screen left, the cursor shown), and `fg` brings it back on
/// a freshly drawn screen that takes keys again (#14).
#[test]
fn ctrl_z_suspends_and_fg_resumes() {
    let script = r#"set -m; "$0" "$1"; echo "viewer stopped"; read line; fg >/dev/null; echo "viewer exited $?"; read line"#;
    let args = ["-c".to_string(), script.to_string(), env!("CARGO_BIN_EXE_trisect").to_string(), scene()];
    let mut p = Pty::spawn_program((100, 30), &[], true, "bash", &args);
    let want = expected_frame("", 100, 30);
    p.wait_for_frame(&want, "start");
    let before = p.output.len();
    p.write(b"\x1a");
    // The shell writes below the last screen line (the model does not scroll): look in the
    // bytes.
    p.wait_for_bytes(b"viewer stopped", "after Ctrl-Z");
    let t = termios(p.slave.as_raw_fd());
    assert!(cooked(&t), "the stopped viewer left the terminal raw");
    let since = &p.output[before..];
    assert!(
        find(since, LEAVE_ALT).is_some() && find(since, CURSOR_SHOW).is_some(),
        "the screen was not restored"
    );
    let resumed_at = p.output.len();
    p.write(b"\n");
    // Back: the alternate screen again, raw, and the whole frame drawn afresh.
    p.screen.clear();
    p.wait_for_frame(&want, "after fg");
    assert!(find(&p.output[resumed_at..], ENTER_ALT).is_some(), "fg did not re-enter the alternate screen");
    assert!(!cooked(&termios(p.slave.as_raw_fd())), "the resumed viewer is raw again");
    p.write(b"q");
    p.wait_for_bytes(b"viewer exited 0", "q after fg");
    p.write(b"\n");
}

/// The panels' colours follow the terminal's background (#14): a terminal that answers the
/// OSC 11 query with white gets the light palette (the status bar light grey, 256-colour
/// entry 253), one that does not answer gets the dark one (entry 235), and TRISECT_THEME
/// decides when set. The wait for the answer ends with the DA1 answer, not a timeout.
#[test]
fn the_theme_follows_the_terminal_background() {
    for (env, background, bar) in [
        (None, Some("rgb:ffff/ffff/ffff"), "48;5;253m"),
        (None, Some("rgb:1e1e/1e1e/1e1e"), "48;5;235m"),
        (None, None, "48;5;235m"),
        (Some("light"), None, "48;5;253m"),
    ] {
        let vars: Vec<(&str, &str)> = env.map(|v| ("TRISECT_THEME", v)).into_iter().collect();
        let mut p = Pty::spawn((100, 30), &vars);
        p.background = background;
        let start = Instant::now();
        p.wait_for_text(" r (", "the status line");
        let out = String::from_utf8_lossy(&p.output).to_string();
        assert!(out.contains(bar), "{env:?} {background:?}: no status bar in {bar}");
        if env.is_none() {
            assert!(start.elapsed() < Duration::from_millis(900), "the query waited for its timeout");
        }
        p.quit("q");
    }
}

/// A file whose scene 0 is one small icosphere and whose scene 1 instances it 125 times
/// (2.5 million triangles, whose BVH takes a while), in a scratch folder; and the options
/// that open scene 1 (its size must be allowed explicitly).
fn slow_scene_file() -> String {
    use serde_json::json;
    let dir = std::env::temp_dir().join(format!("trisect-pty-slow-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("slow.gltf");
    if path.is_file() {
        return path.display().to_string();
    }
    let g =
        trisect::generate::generate(&trisect::generate::GenKind::Icosphere { subdivisions: 5, radius: 1.0 })
            .unwrap();
    let m = &g.meshes[0];
    let mut bin: Vec<u8> = m.positions.iter().flat_map(|p| p.iter().flat_map(|c| c.to_le_bytes())).collect();
    let pos_len = bin.len();
    bin.extend(m.indices.iter().flat_map(|i| i.to_le_bytes()));
    std::fs::write(dir.join("slow.bin"), &bin).unwrap();
    let many: Vec<serde_json::Value> =
        (0..125).map(|k| json!({"mesh": 0, "translation": [(k % 5) as f64 * 3.0, (k / 5 % 5) as f64 * 3.0, (k / 25) as f64 * 3.0]})).collect();
    let mut nodes = vec![json!({"mesh": 0})];
    nodes.extend(many);
    let doc = json!({"asset": {"version": "2.0"}, "scene": 0,
        "scenes": [{"nodes": [0]}, {"nodes": (1..=125).collect::<Vec<_>>()}],
        "nodes": nodes,
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": m.positions.len(), "type": "VEC3"},
            {"bufferView": 1, "componentType": 5125, "count": m.indices.len(), "type": "SCALAR"}],
        "bufferViews": [{"buffer": 0, "byteLength": pos_len}, {"buffer": 0, "byteOffset": pos_len, "byteLength": bin.len() - pos_len}],
        "buffers": [{"byteLength": bin.len(), "uri": "slow.bin"}]});
    let tmp = dir.join(format!("slow.gltf.{:?}", std::thread::current().id()));
    std::fs::write(&tmp, serde_json::to_vec(&doc).unwrap()).unwrap();
    std::fs::rename(&tmp, &path).unwrap();
    path.display().to_string()
}

/// Opening a slow scene at start shows its progress, and `q` (or Esc, or Ctrl-C) leaves at
/// once, the terminal restored: the viewer never waits for work it was told to drop (#19).
#[test]
fn a_slow_open_at_start_is_cancelled_by_a_key() {
    let file = slow_scene_file();
    for key in [&b"q"[..], b"\x1b", b"\x03"] {
        let args = [file.clone(), "--scene".into(), "1".into(), "--max-triangles".into(), "3000000".into()];
        let mut p = Pty::spawn_args((100, 30), &[], true, &args);
        p.wait_for_text("cancels", "the opening screen");
        let start = Instant::now();
        p.write(key);
        let (code, _) = p.wait_exit(BOUND, "cancel at start");
        let took = start.elapsed();
        eprintln!("cancel at start with {key:?}: exited in {took:?}");
        assert_eq!(code, 0, "{}", p.stderr());
        assert!(took < Duration::from_secs(1), "cancelling took {took:?}");
        p.assert_restored("cancel at start");
    }
}

/// A slow scene switch (`S`) shows its progress in the status line; `q` cancels it at once
/// and the viewer goes on with the scene it had; a second `q` quits (#19).
#[test]
fn a_slow_scene_switch_is_cancelled_and_the_viewer_goes_on() {
    let file = slow_scene_file();
    let args = [file, "--max-triangles".into(), "3000000".into()];
    let mut p = Pty::spawn_args((120, 30), &[], true, &args);
    p.wait_for_text("20480 triangles", "scene 0");
    p.write(b"S");
    p.wait_for_text("opening scene 1 (scenes 0–1)", "the switch's progress");
    p.wait_for_text(" %… (q", "the phase and how far it is");
    let start = Instant::now();
    p.write(b"q");
    let took = p.wait_for_text("cancelled", "the cancel");
    eprintln!("scene switch cancelled in {took:?} (from the key: {:?})", start.elapsed());
    assert!(start.elapsed() < Duration::from_secs(1), "cancelling took {:?}", start.elapsed());
    let rows = p.screen.text(30, 120);
    assert!(rows.iter().any(|r| r.contains("20480 triangles")), "still scene 0:\n{}", rows.join("\n"));
    p.quit("quit after the cancel");
    p.assert_restored("quit after a cancelled switch");
}

/// A config file is the viewer's habits: found at `$XDG_CONFIG_HOME/trisect/config.toml`, its
/// moved key works and `?` help lists it; a bad one is one line naming the place, on stderr
/// and on the status line, and the viewer starts with the defaults.
#[test]
fn the_viewer_reads_its_config() {
    let home = crate::support::scratch("pty-config");
    std::fs::create_dir_all(home.join("trisect")).unwrap();
    let file = home.join("trisect").join("config.toml");
    std::fs::write(&file, "cells = \"ascii\"\n[keys]\n\"<F2>\" = \"?\"\n\"E\" = \"q\"\n").unwrap();
    let xdg = home.display().to_string();
    let mut p = Pty::spawn((100, 30), &[("XDG_CONFIG_HOME", xdg.as_str())]);
    p.wait_for_text(" r (", "the status line");
    // The hints show the moved keys.
    p.wait_for_text("E quit", "the status line's hint for the moved quit key");
    p.write(b"\x1bOQ"); // F2
    p.wait_for_text("generated from the keymap", "help opened by F2");
    p.wait_for_text("F2", "help lists F2");
    p.write(b"\x1b");
    p.write(b"q"); // q is free now: nothing happens
    std::thread::sleep(Duration::from_millis(200));
    p.pump(Duration::from_millis(100));
    assert!(p.child.try_wait().unwrap().is_none(), "q no longer quits");
    p.write(b"E");
    assert_eq!(p.wait_exit(BOUND, "E quits").0, 0);

    std::fs::write(&file, "theme = \"pink\"\n").unwrap();
    let mut p = Pty::spawn((100, 30), &[("XDG_CONFIG_HOME", xdg.as_str())]);
    p.wait_for_text("is not one of dark, light", "the config error on the status line");
    p.quit("q");
    let err = p.stderr();
    let want = format!(
        "trisect: config {}:1:9: theme: 'pink' is not one of dark, light; starting with the defaults\n",
        file.display()
    );
    assert_eq!(err, want);
}

/// The assignment's triangle in a file of two scenes (the second shifted), for a recorded
/// scene switch.
fn two_scene_file(dir: &std::path::Path) -> String {
    let text = std::fs::read_to_string(scene()).unwrap();
    let mut doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    doc["nodes"] = serde_json::json!([{"mesh": 0}, {"mesh": 0, "translation": [0.75, 0.5, 0.0]}]);
    doc["scenes"] = serde_json::json!([{"nodes": [0]}, {"nodes": [1], "name": "shifted"}]);
    doc["scene"] = serde_json::json!(0);
    let path = dir.join("two.gltf");
    std::fs::write(&path, serde_json::to_vec(&doc).unwrap()).unwrap();
    path.display().to_string()
}

/// Pumps until the screen has not changed for 300 ms (the scene does not animate); returns
/// it.
fn settled_screen(p: &mut Pty) -> Vec<String> {
    let deadline = Instant::now() + BOUND;
    let mut last = Vec::new();
    let mut since = Instant::now();
    loop {
        p.pump(Duration::from_millis(20));
        let now = p.screen.text(p.size.1 as usize, p.size.0 as usize);
        if now != last {
            last = now;
            since = Instant::now();
        } else if since.elapsed() > Duration::from_millis(300) {
            return last;
        }
        assert!(Instant::now() < deadline, "the screen never settled");
    }
}

/// The last frame of `trisect script` replaying the recording at `file` with the command
/// line the recording's header names (which must be the one given here).
fn replayed(file: &std::path::Path, scene: &str, size: (u16, u16)) -> Vec<String> {
    let text = std::fs::read_to_string(file).unwrap();
    let want = format!(
        "#   trisect script {scene} --size {}x{} --color 256 --script {}",
        size.0,
        size.1,
        file.display()
    );
    assert_eq!(text.lines().nth(2), Some(want.as_str()), "{text}");
    let out = Command::new(env!("CARGO_BIN_EXE_trisect"))
        .args(["script", scene, "--size", &format!("{}x{}", size.0, size.1), "--color", "256", "--script"])
        .arg(file)
        .args(["--format", "ansi"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    screen_glyphs(&String::from_utf8(out.stdout).unwrap())
}

/// `--record FILE` writes the session as a script — orbit, a typed ray, a click, the wheel,
/// walkthrough pages, a scene switch, a resize — and `trisect script` replaying it ends on
/// the screen the viewer showed (#15). A file that is not a recording is never replaced.
#[test]
fn a_recorded_session_replays_to_the_same_screen() {
    let dir = crate::support::scratch("pty-record");
    let scene = two_scene_file(&dir);
    let file = dir.join("session.txt");
    let _ = std::fs::remove_file(&file);
    let args = [scene.clone(), "--record".into(), file.display().to_string()];
    let mut p = Pty::spawn_args((110, 32), &[], true, &args);
    p.wait_for_text(" r (", "the status line");
    p.write(b"hh");
    p.pump(Duration::from_millis(150));
    p.write(b":ray 0,0,5 0,0.2,-1\r");
    p.wait_for_text("0.2", "the typed ray");
    p.write(b"\x1b[<0;30;12M\x1b[<0;30;12m"); // a left click at column 29, row 11
    p.pump(Duration::from_millis(150));
    p.write(b"\x1b[<65;30;12M"); // the wheel, down
    p.pump(Duration::from_millis(150));
    p.write(b"w  ");
    p.pump(Duration::from_millis(150));
    p.write(b"S");
    p.wait_for_text("shifted", "scene 1");
    p.resize(100, 30);
    p.pump(Duration::from_millis(150));
    p.write(b"l");
    let live = settled_screen(&mut p);
    p.quit("q after recording");
    let err = p.stderr();
    assert!(err.starts_with("trisect: recorded ") && err.contains("replay: trisect script"), "{err}");
    let text = std::fs::read_to_string(&file).unwrap();
    for part in [":ray 0,0,5 0,0.2,-1<Enter>", "<click:29,11>", "<wheel:down>", "<resize:100x30>", "S"] {
        assert!(text.contains(part), "{part} is recorded:\n{text}");
    }
    let replay = replayed(&file, &scene, (110, 32));
    assert!(shows(&live, &replay), "--- live\n{}\n--- replayed\n{}", live.join("\n"), replay.join("\n"));

    // Recording again over a recording replaces it; over any other file it is refused.
    let other = dir.join("notes.txt");
    std::fs::write(&other, "my notes\n").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_trisect"))
        .args([scene.as_str(), "--record"])
        .arg(&other)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("is not a trisect recording: refusing to replace it")
    );
    assert_eq!(std::fs::read_to_string(&other).unwrap(), "my notes\n");
}

/// `:record start FILE` midway and `:record stop`: the file replays to the screen shown
/// before `:record stop` was typed (what came before the start is in it, marked), and
/// neither command is in it (#15).
#[test]
fn a_recording_started_midway_replays_too() {
    let dir = crate::support::scratch("pty-record-mid");
    let file = dir.join("mid.txt");
    let _ = std::fs::remove_file(&file);
    let mut p = Pty::spawn((100, 30), &[]);
    p.wait_until_up();
    p.write(b"kk");
    p.pump(Duration::from_millis(150));
    p.write(format!(":record start {}\r", file.display()).as_bytes());
    p.wait_for_text("recording to", "the recording starts");
    p.write(b"w:tri 0\r");
    p.pump(Duration::from_millis(150));
    p.write(b" ");
    let live = settled_screen(&mut p);
    p.write(b":record stop\r");
    p.wait_for_text("recorded 9 events", "the recording stops");
    p.write(b"j");
    p.quit("q after :record stop");
    let text = std::fs::read_to_string(&file).unwrap();
    assert!(text.lines().all(|l| l.starts_with('#') || !l.contains("record")), "{text}");
    let body: Vec<&str> = text.lines().skip(4).collect();
    assert_eq!(
        body,
        [
            "# Before `:record start`: what brings the viewer to where the recording began.",
            "kk",
            "# :record start",
            "w",
            ":tri 0<Enter>",
            "<Space>"
        ],
        "{text}"
    );
    let replay = replayed(&file, &scene(), (100, 30));
    assert!(shows(&live, &replay), "--- live\n{}\n--- replayed\n{}", live.join("\n"), replay.join("\n"));
}

/// The built-in scene animates: the ticks the clock gave are recorded as they came, so that
/// the replay stops the ray at the very angle the session stopped it (#15).
#[test]
fn a_recorded_animation_replays_to_the_same_angle() {
    let dir = crate::support::scratch("pty-record-ticks");
    let file = dir.join("ticks.txt");
    let _ = std::fs::remove_file(&file);
    let args = ["@assignment".to_string(), "--record".into(), file.display().to_string()];
    let mut p = Pty::spawn_args((100, 30), &[], true, &args);
    p.wait_for_text(" r (", "the status line");
    std::thread::sleep(Duration::from_millis(700));
    p.write(b"a"); // stop the animation
    let live = settled_screen(&mut p);
    p.quit("q after the animation");
    let text = std::fs::read_to_string(&file).unwrap();
    assert!(text.contains("<tick:"), "{text}");
    let replay = replayed(&file, "@assignment", (100, 30));
    assert!(shows(&live, &replay), "--- live\n{}\n--- replayed\n{}", live.join("\n"), replay.join("\n"));
}
