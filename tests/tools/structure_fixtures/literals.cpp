// Braces inside raw strings, strings, characters and comments are not counted; only the
// last function, which is really too long, is flagged.
#include <string>
#define OPEN_BRACE {
#define LONG_MACRO(x) \
  if (x) {          \
  }

namespace fixture {

// A comment with an unbalanced brace: {
/* and a block comment with two: } }
   over lines { */

const char* kOpen = R"x(" {)x";
const char* kJson = R"x({"a": "})", "b": [}}}]})x";

// A raw string of 32 lines at namespace scope is data, not a function.
const char* kPage = R"(
<html><body>
  <p style="x{0}">line 0 {</p>
  <p style="x{1}">line 1 {</p>
  <p style="x{2}">line 2 {</p>
  <p style="x{3}">line 3 {</p>
  <p style="x{4}">line 4 {</p>
  <p style="x{5}">line 5 {</p>
  <p style="x{6}">line 6 {</p>
  <p style="x{7}">line 7 {</p>
  <p style="x{8}">line 8 {</p>
  <p style="x{9}">line 9 {</p>
  <p style="x{10}">line 10 {</p>
  <p style="x{11}">line 11 {</p>
  <p style="x{12}">line 12 {</p>
  <p style="x{13}">line 13 {</p>
  <p style="x{14}">line 14 {</p>
  <p style="x{15}">line 15 {</p>
  <p style="x{16}">line 16 {</p>
  <p style="x{17}">line 17 {</p>
  <p style="x{18}">line 18 {</p>
  <p style="x{19}">line 19 {</p>
  <p style="x{20}">line 20 {</p>
  <p style="x{21}">line 21 {</p>
  <p style="x{22}">line 22 {</p>
  <p style="x{23}">line 23 {</p>
  <p style="x{24}">line 24 {</p>
  <p style="x{25}">line 25 {</p>
  <p style="x{26}">line 26 {</p>
  <p style="x{27}">line 27 {</p>
  <p style="x{28}">line 28 {</p>
  <p style="x{29}">line 29 {</p>
)";

int short_with_literals() {
  const char open = '{';
  const char quote = '\'';
  const char* close = "}\"}";
  const char* raw = R"delim(  )" } { )delim";
  const char* wide = LR"(})";
  long big = 1'000'000;  // a digit separator is not a character literal: '{'
  int hex = 0xFF'FF;
  return open + quote + close[0] + raw[0] + wide[0] + static_cast<int>(big) + hex;
}

// A long aggregate initializer is a table, not a function.
const int kTable[] = {
    0,
    1,
    2,
    3,
    4,
    5,
    6,
    7,
    8,
    9,
    10,
    11,
    12,
    13,
    14,
    15,
    16,
    17,
    18,
    19,
    20,
    21,
    22,
    23,
    24,
    25,
    26,
    27,
    28,
    29,
    30,
    31,
    32,
    33,
    34,
    35,
    36,
    37,
    38,
    39,
    40,
    41,
    42,
    43,
    44,
    45,
    46,
    47,
    48,
    49,
    50,
    51,
    52,
    53,
    54,
    55,
    56,
    57,
    58,
    59,
    60,
    61,
    62,
    63,
    64,
    65,
    66,
    67,
    68,
    69,
    70,
    71,
    72,
    73,
    74,
    75,
    76,
    77,
    78,
    79,
    80,
    81,
};

enum class Colour : int {
  kColour0,
  kColour1,
  kColour2,
  kColour3,
  kColour4,
  kColour5,
  kColour6,
  kColour7,
  kColour8,
  kColour9,
  kColour10,
  kColour11,
  kColour12,
  kColour13,
  kColour14,
  kColour15,
  kColour16,
  kColour17,
  kColour18,
  kColour19,
  kColour20,
  kColour21,
  kColour22,
  kColour23,
  kColour24,
  kColour25,
  kColour26,
  kColour27,
  kColour28,
  kColour29,
  kColour30,
  kColour31,
  kColour32,
  kColour33,
  kColour34,
  kColour35,
  kColour36,
  kColour37,
  kColour38,
  kColour39,
  kColour40,
  kColour41,
  kColour42,
  kColour43,
  kColour44,
  kColour45,
  kColour46,
  kColour47,
  kColour48,
  kColour49,
  kColour50,
  kColour51,
  kColour52,
  kColour53,
  kColour54,
  kColour55,
  kColour56,
  kColour57,
  kColour58,
  kColour59,
  kColour60,
  kColour61,
  kColour62,
  kColour63,
  kColour64,
  kColour65,
  kColour66,
  kColour67,
  kColour68,
  kColour69,
  kColour70,
  kColour71,
  kColour72,
  kColour73,
  kColour74,
  kColour75,
  kColour76,
  kColour77,
  kColour78,
  kColour79,
  kColour80,
  kColour81,
};

extern "C" {
int c_function(int total) {
  total += 0;
  total += 1;
  total += 2;
  total += 3;
  total += 4;
  total += 5;
  total += 6;
  total += 7;
  total += 8;
  total += 9;
  total += 10;
  total += 11;
  total += 12;
  total += 13;
  total += 14;
  total += 15;
  total += 16;
  total += 17;
  total += 18;
  total += 19;
  total += 20;
  total += 21;
  total += 22;
  total += 23;
  total += 24;
  total += 25;
  total += 26;
  total += 27;
  total += 28;
  total += 29;
  total += 30;
  total += 31;
  total += 32;
  total += 33;
  total += 34;
  total += 35;
  total += 36;
  total += 37;
  total += 38;
  total += 39;
  return total;
}
}

// A function exactly at the limit: 78 statement lines plus its two braces.
int at_limit(int total) {
  total += 0;
  total += 1;
  total += 2;
  total += 3;
  total += 4;
  total += 5;
  total += 6;
  total += 7;
  total += 8;
  total += 9;
  total += 10;
  total += 11;
  total += 12;
  total += 13;
  total += 14;
  total += 15;
  total += 16;
  total += 17;
  total += 18;
  total += 19;
  total += 20;
  total += 21;
  total += 22;
  total += 23;
  total += 24;
  total += 25;
  total += 26;
  total += 27;
  total += 28;
  total += 29;
  total += 30;
  total += 31;
  total += 32;
  total += 33;
  total += 34;
  total += 35;
  total += 36;
  total += 37;
  total += 38;
  total += 39;
  total += 40;
  total += 41;
  total += 42;
  total += 43;
  total += 44;
  total += 45;
  total += 46;
  total += 47;
  total += 48;
  total += 49;
  total += 50;
  total += 51;
  total += 52;
  total += 53;
  total += 54;
  total += 55;
  total += 56;
  total += 57;
  total += 58;
  total += 59;
  total += 60;
  total += 61;
  total += 62;
  total += 63;
  total += 64;
  total += 65;
  total += 66;
  total += 67;
  total += 68;
  total += 69;
  total += 70;
  total += 71;
  total += 72;
  total += 73;
  total += 74;
  total += 75;
  total += 76;
  return total;
}

int after_literals(int total) {  // expect: function after_literals is 82 lines (at most 80)
  total -= 1'000 + '}';
  total -= 1;
  total -= 2;
  total -= 3;
  total -= 4;
  total -= 5;
  total -= 6;
  total -= 7;
  total -= 8;
  total -= 9;
  total -= 10;
  total -= 11;
  total -= 12;
  total -= 13;
  total -= 14;
  total -= 15;
  total -= 16;
  total -= 17;
  total -= 18;
  total -= 19;
  total -= 20;
  total -= 21;
  total -= 22;
  total -= 23;
  total -= 24;
  total -= 25;
  total -= 26;
  total -= 27;
  total -= 28;
  total -= 29;
  total -= 30;
  total -= 31;
  total -= 32;
  total -= 33;
  total -= 34;
  total -= 35;
  total -= 36;
  total -= 37;
  total -= 38;
  total -= 39;
  total -= 40;
  total -= 41;
  total -= 42;
  total -= 43;
  total -= 44;
  total -= 45;
  total -= 46;
  total -= 47;
  total -= 48;
  total -= 49;
  total -= 50;
  total -= 51;
  total -= 52;
  total -= 53;
  total -= 54;
  total -= 55;
  total -= 56;
  total -= 57;
  total -= 58;
  total -= 59;
  total -= 60;
  total -= 61;
  total -= 62;
  total -= 63;
  total -= 64;
  total -= 65;
  total -= 66;
  total -= 67;
  total -= 68;
  total -= 69;
  total -= 70;
  total -= 71;
  total -= 72;
  total -= 73;
  total -= 74;
  total -= 75;
  total -= 76;
  total -= 77;
  total -= 78;
  return total;
}

}  // namespace fixture
