// Which recorded frame is on screen during a replay. Frame payloads carry their step and
// time but not their index in the recording, and the server sends at most its frame rate,
// skipping recorded frames at high speed; the status messages (about once a second, and
// after a seek or pause) say the index of the frame under the server's cursor and its time.
// Between statuses the index is the last status's plus the time since it over the time per
// recorded frame, learned from two statuses.

export class ReplayIndex {
  private anchorFrame = 0;
  private anchorTime: number | null = null;
  private lastTime: number | null = null;
  /** Seconds of simulated time per recorded frame, once two statuses have told it. */
  private perFrame: number | null = null;
  current = 0;
  frames = 0;

  /** A status: the frame index under the server's cursor, and its time (null if not sent). */
  status(frame: number, time: number | null, frames: number): number {
    this.frames = frames;
    if (time !== null && this.anchorTime !== null && frame !== this.anchorFrame) {
      const d = (time - this.anchorTime) / (frame - this.anchorFrame);
      if (d > 0 && Number.isFinite(d)) this.perFrame = d;
    }
    this.anchorFrame = frame;
    this.anchorTime = time;
    this.lastTime = time;
    this.current = this.clamp(frame);
    return this.current;
  }

  /** A seek was asked for: the next frame to arrive is `frame`. */
  seek(frame: number): void {
    this.anchorFrame = frame;
    this.anchorTime = null;
    this.lastTime = null;
    this.current = this.clamp(frame);
  }

  /** A frame of simulated time `time` arrived: its index. */
  frame(time: number): number {
    if (this.anchorTime === null) {
      this.anchorTime = time;
      this.current = this.clamp(this.anchorFrame);
    } else if (this.perFrame !== null) {
      this.current = this.clamp(this.anchorFrame + Math.round((time - this.anchorTime) / this.perFrame));
    } else if (this.lastTime !== null && time > this.lastTime) {
      // Not learned yet: count frames.
      this.current = this.clamp(this.current + 1);
    }
    this.lastTime = time;
    return this.current;
  }

  private clamp(i: number): number {
    return Math.max(0, Math.min(i, Math.max(0, this.frames - 1)));
  }
}
