import { describe, expect, it } from "vitest";
import { cautionLabel, p0FromSlider, p0Label, P0_NOMINAL, P0_RAVENOUS, persistenceLabel, scaledBox, sliderFromP0 } from "../src/habits";
import { decodeFrame } from "../src/protocol";
import { codeName, eventText } from "../src/ticker";
import { fixtureBytes } from "./fixtures";

describe("event ticker", () => {
  it("says what happened for the events worth news, in words", () => {
    const f = decodeFrame(fixtureBytes("hand-made.bin"));
    const lines = f.events.map(eventText);
    expect(lines).toEqual([
      "fish 1 ate food 128",
      "fish 5 ate fish 200",
      "fish 200 is hooked",
      null, // intention changes are not news
      "fish 201 courtship: nuzzling",
      "fish 201 and fish 1 mated",
      "fish 70000 was reset (non-finite body)",
      null,
      null,
      "fish 0 ended its courtship",
    ]);
  });

  it("names codes from the header's lists, numbers the unnamed", () => {
    expect(codeName(["none", "avoid"], 1)).toBe("avoid");
    expect(codeName(["none"], 7)).toBe("#7");
    expect(codeName(undefined, 0)).toBe("#0");
  });
});

describe("habit controls", () => {
  it("the appetite slider is logarithmic and round-trips", () => {
    expect(p0FromSlider(0)).toBeCloseTo(1e-4, 12);
    expect(p0FromSlider(1)).toBeCloseTo(0.1, 12);
    for (const p0 of [P0_NOMINAL, P0_RAVENOUS, 0.02]) expect(p0FromSlider(sliderFromP0(p0))).toBeCloseTo(p0, 12);
    expect(p0Label(P0_NOMINAL)).toBe("0.00067 nominal");
    expect(p0Label(P0_RAVENOUS)).toBe("0.0050 ravenous");
  });

  it("caution scales the sensitivity box by 2^c within the server's limits", () => {
    expect(scaledBox([1, 0.5, 0.4], 0)).toEqual([1, 0.5, 0.4]);
    expect(scaledBox([1, 0.5, 0.4], 1)).toEqual([2, 1, 0.8]);
    expect(scaledBox([1, 0.5, 0.4], -1)).toEqual([0.5, 0.25, 0.2]);
    expect(scaledBox([8, 0.5, 0.01], 1)).toEqual([10, 1, 0.02]);
    expect(cautionLabel(1)).toBe("×2.00 timid");
    expect(cautionLabel(-1)).toBe("×0.50 courageous");
    expect(persistenceLabel(0.1)).toBe("0.1 BL fickle");
    expect(persistenceLabel(5)).toBe("5.0 BL devoted");
  });
});
