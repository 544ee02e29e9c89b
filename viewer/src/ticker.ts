// The event ticker's lines: what happened, in words, from a frame's events.

import { COURTSHIP_STAGES, type Event } from "./protocol";

/** The ticker line of an event, or null for events the ticker leaves out. */
export function eventText(e: Event): string | null {
  switch (e.type) {
    case "FoodEaten":
      return `fish ${e.fish} ate food ${e.food}`;
    case "PreyEaten":
      return `fish ${e.predator} ate fish ${e.prey}`;
    case "Hooked":
      return `fish ${e.fish} is hooked`;
    case "Mated":
      return `fish ${e.male} and fish ${e.female} mated`;
    case "CourtshipStage":
      return e.stage === 0
        ? `fish ${e.fish} ended its courtship`
        : `fish ${e.fish} courtship: ${COURTSHIP_STAGES[e.stage] ?? `stage ${e.stage}`}`;
    case "NonfiniteReset":
      return `fish ${e.fish} was reset (non-finite body)`;
    // Intention changes are many a second, and contacts are health counts: not news.
    case "IntentionChanged":
    case "ObstaclePenetration":
    case "FishInterpenetration":
      return null;
  }
}

/** The name of code `code` in a list of code names, or the bare number. */
export function codeName(names: readonly string[] | undefined, code: number): string {
  return names?.[code] ?? `#${code}`;
}
