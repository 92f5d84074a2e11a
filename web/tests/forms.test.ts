import { describe, expect, it } from "vitest";
import { shortNumber } from "../src/builder/forms";

describe("shortNumber", () => {
  it("writes long small numbers in exponent form that reads back the same", () => {
    expect(shortNumber("0.000044")).toBe("4.4e-5");
    expect(Number(shortNumber("0.000044"))).toBe(4.4e-5);
    expect(shortNumber("-3.853")).toBe("-3.853");
    expect(shortNumber("100000")).toBe("100000");
    expect(shortNumber("12345678900")).toBe("12345678900"); // "1.23456789e10" is longer
    expect(shortNumber("abc")).toBe("abc");
  });
});
