//! The Pi camera as a child process (`rpicam-vid` writing raw I420 frames to its output), read on
//! a thread of its own so that the control loop takes the newest frame without waiting.

use std::io::BufReader;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{Receiver, TryRecvError, channel};

use image::RgbImage;

use crate::camera_stream::read_i420_frame;
use crate::error::HardwareError;

/// The camera process and the frames it delivers.
pub struct PiCamera {
    child: Child,
    frames: Receiver<Result<RgbImage, String>>,
}

impl PiCamera {
    /// Starts `command` (run by `sh -c`), which must write raw I420 frames of `width x height` to
    /// its standard output.
    pub fn start(command: &str, width: u32, height: u32) -> Result<Self, HardwareError> {
        let mut child = Command::new("sh")
            .args(["-c", command])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .map_err(|e| HardwareError(format!("camera command `{command}`: {e}")))?;
        let stdout = child.stdout.take().expect("stdout is piped");
        let (send, frames) = channel();
        std::thread::spawn(move || {
            let mut stream = BufReader::new(stdout);
            loop {
                let frame = match read_i420_frame(&mut stream, width, height) {
                    Ok(Some(f)) => Ok(f),
                    Ok(None) => Err("the camera stream ended".to_string()),
                    Err(e) => Err(e.to_string()),
                };
                let end = frame.is_err();
                if send.send(frame).is_err() || end {
                    return;
                }
            }
        });
        Ok(Self { child, frames })
    }

    /// The newest frame since the last call, if any.
    pub fn latest(&mut self) -> Result<Option<RgbImage>, HardwareError> {
        let mut newest = None;
        loop {
            match self.frames.try_recv() {
                Ok(Ok(frame)) => newest = Some(frame),
                Ok(Err(e)) => return Err(HardwareError(format!("camera: {e}"))),
                Err(TryRecvError::Empty) => return Ok(newest),
                Err(TryRecvError::Disconnected) => {
                    return Err(HardwareError("camera: the frame reader stopped".into()));
                }
            }
        }
    }
}

impl Drop for PiCamera {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}
