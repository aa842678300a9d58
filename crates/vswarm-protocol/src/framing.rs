//! Length-delimited framing of postcard messages over any byte stream.

use std::fmt;
use std::io::{self, Read, Write};

use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::MAX_MESSAGE_BYTES;

/// Why a message could not be read or written.
#[derive(Debug)]
pub enum ProtocolError {
    /// The peer closed the connection before a message began.
    Closed,
    /// Reading or writing failed (including a timeout, as `WouldBlock` or `TimedOut`).
    Io(io::Error),
    /// A length beyond [`MAX_MESSAGE_BYTES`].
    TooLarge(usize),
    /// The bytes are not a message of the expected kind.
    Malformed(String),
}

impl fmt::Display for ProtocolError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ProtocolError::Closed => f.write_str("connection closed"),
            ProtocolError::Io(e) => write!(f, "i/o error: {e}"),
            ProtocolError::TooLarge(n) => write!(
                f,
                "message of {n} bytes: the limit is {MAX_MESSAGE_BYTES} bytes"
            ),
            ProtocolError::Malformed(e) => write!(f, "malformed message: {e}"),
        }
    }
}

impl std::error::Error for ProtocolError {}

impl ProtocolError {
    /// Whether the error is a read timeout.
    pub fn is_timeout(&self) -> bool {
        matches!(self, ProtocolError::Io(e) if matches!(e.kind(), io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut))
    }
}

/// Writes `message` with its length prefix and flushes.
pub fn write_message<T: Serialize>(w: &mut impl Write, message: &T) -> Result<(), ProtocolError> {
    let bytes =
        postcard::to_stdvec(message).map_err(|e| ProtocolError::Malformed(e.to_string()))?;
    if bytes.len() > MAX_MESSAGE_BYTES {
        return Err(ProtocolError::TooLarge(bytes.len()));
    }
    let mut framed = Vec::with_capacity(4 + bytes.len());
    framed.extend_from_slice(&(bytes.len() as u32).to_le_bytes());
    framed.extend_from_slice(&bytes);
    w.write_all(&framed).map_err(ProtocolError::Io)?;
    w.flush().map_err(ProtocolError::Io)
}

/// Reads one message. A stream ending cleanly before the length is [`ProtocolError::Closed`];
/// ending inside a message is an i/o error.
pub fn read_message<T: DeserializeOwned>(r: &mut impl Read) -> Result<T, ProtocolError> {
    let mut length = [0u8; 4];
    let mut filled = 0;
    while filled < 4 {
        match r.read(&mut length[filled..]) {
            Ok(0) if filled == 0 => return Err(ProtocolError::Closed),
            Ok(0) => {
                return Err(ProtocolError::Io(io::Error::new(
                    io::ErrorKind::UnexpectedEof,
                    "connection closed inside a length prefix",
                )));
            }
            Ok(n) => filled += n,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => return Err(ProtocolError::Io(e)),
        }
    }
    let length = u32::from_le_bytes(length) as usize;
    if length > MAX_MESSAGE_BYTES {
        return Err(ProtocolError::TooLarge(length));
    }
    let mut bytes = vec![0u8; length];
    r.read_exact(&mut bytes).map_err(ProtocolError::Io)?;
    let (message, rest) = postcard::take_from_bytes::<T>(&bytes)
        .map_err(|e| ProtocolError::Malformed(e.to_string()))?;
    if !rest.is_empty() {
        return Err(ProtocolError::Malformed(format!(
            "{} bytes after the message",
            rest.len()
        )));
    }
    Ok(message)
}
