// The equation language's lexer and Pratt parser (see expression.hpp).
#include "src/equations/expression.hpp"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "src/equations/math_functions.hpp"

namespace odeatlas::equations {

namespace {

struct Token {
  enum class Kind { number, name, symbol, end };
  Kind kind = Kind::end;
  std::string text;  ///< a name, a symbol ("+", "**", ...), or a number as written
  double value = 0;
  std::size_t offset = 0;
};

std::vector<Token> tokens_of(const std::string& s) {
  std::vector<Token> out;
  std::size_t i = 0;
  auto letter = [](char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; };
  auto digit = [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; };
  while (i < s.size()) {
    const char c = s[i];
    if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
      continue;
    }
    Token t;
    t.offset = i;
    if (letter(c)) {
      std::size_t j = i;
      while (j < s.size() && (letter(s[j]) || digit(s[j]))) ++j;
      t.kind = Token::Kind::name;
      t.text = s.substr(i, j - i);
      i = j;
    } else if (digit(c) || (c == '.' && i + 1 < s.size() && digit(s[i + 1]))) {
      std::size_t j = i;
      while (j < s.size() && digit(s[j])) ++j;
      if (j < s.size() && s[j] == '.') {
        ++j;
        while (j < s.size() && digit(s[j])) ++j;
      }
      if (j < s.size() && (s[j] == 'e' || s[j] == 'E')) {
        std::size_t k = j + 1;
        if (k < s.size() && (s[k] == '+' || s[k] == '-')) ++k;
        if (k >= s.size() || !digit(s[k])) throw SyntaxError(j, "the number's exponent has no digits");
        while (k < s.size() && digit(s[k])) ++k;
        j = k;
      }
      if (j < s.size() && letter(s[j])) throw SyntaxError(j, "a name cannot start right after a number (write 2*x, not 2x)");
      t.kind = Token::Kind::number;
      t.text = s.substr(i, j - i);
      errno = 0;
      t.value = std::strtod(t.text.c_str(), nullptr);
      if (errno == ERANGE && std::isinf(t.value)) throw SyntaxError(i, "the number " + t.text + " is too large for a double");
      i = j;
    } else if (c == '*' && i + 1 < s.size() && s[i + 1] == '*') {
      t.kind = Token::Kind::symbol;
      t.text = "^";
      i += 2;
    } else if (std::string("+-*/^(),=").find(c) != std::string::npos) {
      t.kind = Token::Kind::symbol;
      t.text = std::string(1, c);
      ++i;
    } else {
      throw SyntaxError(i, std::string("unexpected character '") + c + "'");
    }
    out.push_back(t);
  }
  Token end;
  end.offset = s.size();
  out.push_back(end);
  return out;
}

std::string describe(const Token& t) {
  switch (t.kind) {
    case Token::Kind::end: return "the end";
    case Token::Kind::number: return "the number " + t.text;
    case Token::Kind::name: return "'" + t.text + "'";
    default: return "'" + t.text + "'";
  }
}

/// Binding powers of the infix operators (0: not one); ^ is right-associative and binds tighter
/// than a sign, so -x^2 = -(x^2), and x^-2 reads its exponent as a signed operand.
int left_power(const Token& t) {
  if (t.kind != Token::Kind::symbol) return 0;
  if (t.text == "+" || t.text == "-") return 10;
  if (t.text == "*" || t.text == "/") return 20;
  if (t.text == "^") return 40;
  return 0;
}
constexpr int sign_power = 30;

class Parser {
 public:
  explicit Parser(const std::string& text) : tokens_(tokens_of(text)) {}

  Expression whole() {
    Expression e = expression(0);
    expect_end();
    return e;
  }

  Assignment assignment() {
    const Token& target = next();
    if (target.kind != Token::Kind::name)
      throw SyntaxError(target.offset, "expected the state to assign (name = expression), found " + describe(target));
    const Token& eq = next();
    if (eq.kind != Token::Kind::symbol || eq.text != "=")
      throw SyntaxError(eq.offset, "expected '=' after '" + target.text + "', found " + describe(eq));
    Assignment a;
    a.target = target.text;
    a.target_offset = target.offset;
    a.value = expression(0);
    expect_end();
    return a;
  }

 private:
  const Token& peek() const { return tokens_[at_]; }
  const Token& next() { return tokens_[at_ < tokens_.size() - 1 ? at_++ : at_]; }
  bool is(const char* symbol) const { return peek().kind == Token::Kind::symbol && peek().text == symbol; }

  void expect_end() {
    if (peek().kind != Token::Kind::end) {
      if (is(")")) throw SyntaxError(peek().offset, "')' without a matching '('");
      throw SyntaxError(peek().offset, "expected an operator or the end, found " + describe(peek()));
    }
  }

  Expression expression(int min_power) {
    Expression left = prefix();
    for (;;) {
      const Token& op = peek();
      const int power = left_power(op);
      if (power == 0 || power <= min_power) {
        if (op.kind == Token::Kind::name || op.kind == Token::Kind::number || is("("))
          throw SyntaxError(op.offset, "expected an operator before " + describe(op) + " (write 2*x, not 2 x)");
        return left;
      }
      next();
      Expression e;
      e.offset = left.offset;
      if (op.text == "^") {
        e.kind = Expression::Kind::power;
        e.operands = {std::move(left), expression(power - 1)};
      } else {
        e.kind = op.text == "+" ? Expression::Kind::add
                 : op.text == "-" ? Expression::Kind::subtract
                 : op.text == "*" ? Expression::Kind::multiply
                                  : Expression::Kind::divide;
        e.operands = {std::move(left), expression(power)};
      }
      left = std::move(e);
    }
  }

  Expression prefix() {
    const Token t = next();
    Expression e;
    e.offset = t.offset;
    if (t.kind == Token::Kind::number) {
      e.kind = Expression::Kind::number;
      e.value = t.value;
      return e;
    }
    if (t.kind == Token::Kind::name) {
      if (!is("(")) {
        if (find_math_function(t.text)) throw SyntaxError(t.offset, "'" + t.text + "' is a function: write " + t.text + "(...)");
        e.kind = Expression::Kind::name;
        e.name = t.text;
        return e;
      }
      const MathFunction* f = find_math_function(t.text);
      if (!f) throw SyntaxError(t.offset, "unknown function '" + t.text + "' (known: " + math_function_names() + ")");
      next();
      e.kind = Expression::Kind::call;
      e.name = t.text;
      if (!is(")"))
        for (;;) {
          e.operands.push_back(expression(0));
          if (!is(",")) break;
          next();
        }
      const Token& close = next();
      if (close.kind != Token::Kind::symbol || close.text != ")")
        throw SyntaxError(close.offset, "expected ',' or ')' in the arguments of " + t.text + ", found " + describe(close));
      const int n = static_cast<int>(e.operands.size());
      if (f->arity >= 0 && n != f->arity)
        throw SyntaxError(t.offset, t.text + " takes " + std::to_string(f->arity) + " argument" + (f->arity == 1 ? "" : "s") +
                                        ", given " + std::to_string(n));
      if (f->arity == -2 && n < 2) throw SyntaxError(t.offset, t.text + " takes two or more arguments, given " + std::to_string(n));
      return e;
    }
    if (t.kind == Token::Kind::symbol && (t.text == "-" || t.text == "+")) {
      Expression operand = expression(sign_power);
      if (t.text == "+") return operand;
      e.kind = Expression::Kind::negate;
      e.operands = {std::move(operand)};
      return e;
    }
    if (t.kind == Token::Kind::symbol && t.text == "(") {
      Expression inner = expression(0);
      const Token& close = next();
      if (close.kind != Token::Kind::symbol || close.text != ")")
        throw SyntaxError(close.offset, "expected ')' to close the '(' at column " + std::to_string(t.offset + 1) + ", found " +
                                            describe(close));
      return inner;
    }
    if (t.kind == Token::Kind::end) throw SyntaxError(t.offset, t.offset == 0 ? "the expression is empty" : "the expression ends too soon");
    throw SyntaxError(t.offset, "expected a number, a name or '(', found " + describe(t));
  }

  std::vector<Token> tokens_;
  std::size_t at_ = 0;
};

}  // namespace

Expression parse_expression(const std::string& text) { return Parser(text).whole(); }

Assignment parse_assignment(const std::string& text) { return Parser(text).assignment(); }

}  // namespace odeatlas::equations
