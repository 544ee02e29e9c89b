// Capture: the Record button records the canvas (MediaRecorder, 30 frames a second) to a
// WebM video, downloaded when stopped.

import type { Ui } from "./dom";
import type { PageState } from "./state";

/** The WebM types tried, best first. */
export const CAPTURE_TYPES = ["video/webm;codecs=vp9", "video/webm;codecs=vp8", "video/webm"];

/** The first of CAPTURE_TYPES the browser can record, or undefined. */
export function captureType(isTypeSupported: (type: string) => boolean): string | undefined {
  return CAPTURE_TYPES.find((t) => isTypeSupported(t));
}

/** The downloaded video's name: the scene's and the time recording stopped. */
export function captureFileName(sceneName: string, when: Date): string {
  return `shoal-${sceneName || "view"}-${when.toISOString().replace(/[:.]/g, "-")}.webm`;
}

export function createCapture(state: PageState, ui: Ui, showBanner: (text: string, sticky: boolean) => void) {
  const capture = state.capture;
  const { canvas } = ui;

  function showRecording(on: boolean): void {
    ui.capture.textContent = on ? "Stop" : "Record";
    ui.capture.setAttribute("aria-pressed", String(on));
  }

  /** Starts recording, or stops it and downloads the video. */
  function toggleCapture(): void {
    if (capture.recorder) {
      capture.recorder.stop();
      return;
    }
    if (typeof MediaRecorder === "undefined" || !canvas.captureStream) {
      showBanner("this browser cannot record the canvas (no MediaRecorder)", false);
      return;
    }
    const type = captureType((t) => MediaRecorder.isTypeSupported(t));
    if (!type) {
      showBanner("this browser cannot record WebM video", false);
      return;
    }
    const r = new MediaRecorder(canvas.captureStream(30), { mimeType: type, videoBitsPerSecond: 8_000_000 });
    capture.chunks = [];
    r.ondataavailable = (e) => {
      if (e.data.size > 0) capture.chunks.push(e.data);
    };
    r.onstop = () => {
      const blob = new Blob(capture.chunks, { type: "video/webm" });
      const a = document.createElement("a");
      a.href = URL.createObjectURL(blob);
      a.download = captureFileName(state.scene.info.name, new Date());
      document.body.append(a);
      a.click();
      a.remove();
      window.setTimeout(() => URL.revokeObjectURL(a.href), 10_000);
      capture.recorder = null;
      showRecording(false);
    };
    r.start(1000);
    capture.recorder = r;
    showRecording(true);
  }

  return { toggleCapture };
}
