// The spoken command language of semcage (issue 4), after the voice vocabulary of Scalas et al.
// 2020, "A first step towards cage-based deformation in Virtual Reality" (§4.2: select,
// discard, level n, hide cage, hide control points). JSGF: Sun Microsystems, "JSpeech Grammar
// Format", W3C Note, 5 June 2000.

#include "semcage/voice/grammar.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <set>
#include <sstream>

#include "semcage/core/error.h"

namespace semcage::voice {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string join(const std::vector<std::string>& w, const char* sep = " ") {
  std::string out;
  for (std::size_t i = 0; i < w.size(); ++i) out += (i ? sep : "") + w[i];
  return out;
}

const char* const kDigits[] = {"zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine"};
const char* const kTeens[] = {"ten",     "eleven",  "twelve",    "thirteen", "fourteen",
                              "fifteen", "sixteen", "seventeen", "eighteen", "nineteen"};
const char* const kTens[] = {"", "", "twenty", "thirty", "forty", "fifty", "sixty", "seventy", "eighty", "ninety"};

}  // namespace

// ---- dictionary ----

PronouncingDictionary PronouncingDictionary::load(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw InputError(path, "cannot open the pronouncing dictionary");
  return parse(f, path);
}

PronouncingDictionary PronouncingDictionary::parse(std::istream& in, const std::string& source) {
  PronouncingDictionary d;
  d.words_.reserve(140000);
  std::string line;
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    if (line.empty() || line[0] == '#' || line[0] == ';') continue;
    const auto sp = line.find_first_of(" \t");
    if (sp == std::string::npos) throw InputError(source, n, "a word with no pronunciation: '" + line + "'");
    std::string word = lower(line.substr(0, sp));
    if (const auto paren = word.find('('); paren != std::string::npos && word.back() == ')')
      word.resize(paren);  // "select(2)" is another way to say "select"
    std::string phones;
    std::istringstream ps(line.substr(sp));
    for (std::string p; ps >> p;) {
      if (p[0] == '#') break;  // a trailing comment
      phones += (phones.empty() ? "" : " ") + p;
    }
    if (phones.empty()) throw InputError(source, n, "a word with no pronunciation: '" + word + "'");
    d.words_[word].push_back(std::move(phones));
  }
  return d;
}

const std::vector<std::string>& PronouncingDictionary::pronunciations(const std::string& word) const {
  static const std::vector<std::string> none;
  const auto it = words_.find(word);
  return it == words_.end() ? none : it->second;
}

void PronouncingDictionary::add(const std::string& word, const std::string& phones) {
  words_[lower(word)].push_back(phones);
}

// ---- speakable names ----

std::vector<std::string> number_words(const std::string& digits) {
  std::string d = digits;
  while (d.size() > 1 && d[0] == '0') d.erase(0, 1);
  std::vector<std::string> out;
  if (d.size() == 1) return {kDigits[d[0] - '0']};
  if (d.size() == 2) {
    const int v = (d[0] - '0') * 10 + (d[1] - '0');
    if (v < 20) return {kTeens[v - 10]};
    out.push_back(kTens[v / 10]);
    if (v % 10) out.push_back(kDigits[v % 10]);
    return out;
  }
  for (const char c : d) out.push_back(kDigits[c - '0']);
  return out;
}

std::vector<std::string> speakable_words(const std::string& name) {
  std::vector<std::string> out;
  std::string cur;
  enum { None, Letter, Digit } kind = None;
  auto flush = [&] {
    if (cur.empty()) return;
    if (kind == Digit) {
      for (auto& w : number_words(cur)) out.push_back(w);
    } else {
      // Apostrophes belong inside a word ("bob's") but not at its ends.
      while (!cur.empty() && cur.back() == '\'') cur.pop_back();
      while (!cur.empty() && cur.front() == '\'') cur.erase(0, 1);
      if (!cur.empty()) out.push_back(lower(cur));
    }
    cur.clear();
    kind = None;
  };
  for (std::size_t i = 0; i < name.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    if (std::isdigit(c)) {
      if (kind != Digit) flush();
      kind = Digit;
      cur += static_cast<char>(c);
    } else if (std::isalpha(c) || c >= 0x80 || (c == '\'' && kind == Letter)) {
      // Bytes of UTF-8 letters ("Épaule") stay in their word: the dictionary does not have it and
      // the name is reported as unspeakable, rather than said as its ASCII rest ("paule").
      if (kind == Digit) flush();
      // CamelCase: a capital after a lower-case letter starts a word ("LeftFoot"); so does the
      // last capital of a run followed by lower case ("HTMLParser" -> "html parser").
      if (kind == Letter && std::isupper(c) && !cur.empty()) {
        const unsigned char prev = static_cast<unsigned char>(cur.back());
        const bool next_lower = i + 1 < name.size() && std::islower(static_cast<unsigned char>(name[i + 1]));
        if (std::islower(prev) || (std::isupper(prev) && next_lower)) flush();
      }
      kind = Letter;
      cur += static_cast<char>(c);
    } else {
      flush();
      if (c == '&') out.emplace_back("and");
      if (c == '+') out.emplace_back("plus");
    }
  }
  flush();
  return out;
}

// ---- phrases ----

std::string Phrase::text() const { return join(words); }

const Phrase* Grammar::find(const std::string& spoken) const {
  const auto it = index.find(spoken);
  return it == index.end() ? nullptr : &phrases[it->second];
}

std::vector<std::string> Grammar::vocabulary() const {
  std::set<std::string> s;
  for (const auto& p : phrases) s.insert(p.words.begin(), p.words.end());
  return {s.begin(), s.end()};
}

std::optional<std::string> command_text(const Grammar& grammar, const std::string& spoken) {
  const Phrase* p = grammar.find(spoken);
  if (!p) return std::nullopt;
  return to_string(p->command);
}

namespace {

struct Builder {
  const PronouncingDictionary& dict;
  Grammar& g;

  /// True when every word can be said; guesses compounds and acronyms into g.extra_words.
  bool speakable(const std::vector<std::string>& words, std::vector<std::string>* missing,
                 const std::string& original) {
    bool ok = true;
    for (const auto& w : words) {
      if (dict.contains(w) || g.extra_words.count(w)) continue;
      if (auto guess = guess_pronunciation(w, original)) {
        g.extra_words[w] = *guess;
        continue;
      }
      ok = false;
      if (missing) missing->push_back(w);
    }
    return ok;
  }

  std::optional<std::string> guess_pronunciation(const std::string& w, const std::string& original) {
    const bool letters = std::all_of(w.begin(), w.end(), [](unsigned char c) { return std::isalpha(c); });
    if (!letters) return std::nullopt;
    // A compound of two dictionary words, the most balanced split first ("lifebuoy").
    if (w.size() >= 6) {
      std::vector<std::size_t> cuts;
      for (std::size_t i = 3; i + 3 <= w.size(); ++i) cuts.push_back(i);
      std::sort(cuts.begin(), cuts.end(), [&](std::size_t a, std::size_t b) {
        const auto ba = std::min(a, w.size() - a), bb = std::min(b, w.size() - b);
        return ba != bb ? ba > bb : a < b;
      });
      for (const auto i : cuts) {
        const std::string a = w.substr(0, i), b = w.substr(i);
        if (dict.contains(a) && dict.contains(b)) {
          g.notes.push_back("'" + w + "' (in '" + original + "') is not in the dictionary; said as '" + a + "' + '" +
                            b + "'");
          return dict.pronunciations(a)[0] + " " + dict.pronunciations(b)[0];
        }
      }
    }
    // A short acronym written in capitals in the name ("CPU"): spelled letter by letter.
    std::string upper = w;
    std::transform(upper.begin(), upper.end(), upper.begin(), [](unsigned char c) { return std::toupper(c); });
    const bool caps = original.find(upper) != std::string::npos;
    if (caps && w.size() <= 5) {
      std::string phones;
      for (const char c : w) {
        const std::string letter(1, c);
        if (!dict.contains(letter)) return std::nullopt;
        phones += (phones.empty() ? "" : " ") + dict.pronunciations(letter)[0];
      }
      g.notes.push_back("'" + w + "' (in '" + original + "') is not in the dictionary; spelled letter by letter");
      return phones;
    }
    return std::nullopt;
  }

  void add(std::vector<std::string> words, const Command& c) {
    const std::string text = join(words);
    if (g.index.count(text)) return;  // the first meaning wins; collisions are noted by callers
    g.index[text] = g.phrases.size();
    g.phrases.push_back({std::move(words), c});
  }

  /// Adds a fixed phrase when its words are in the dictionary; notes it otherwise.
  void fixed(const std::string& text, const Command& c) {
    std::vector<std::string> words;
    std::istringstream s(text);
    for (std::string w; s >> w;) words.push_back(w);
    std::vector<std::string> missing;
    if (!speakable(words, &missing, text)) {
      g.notes.push_back("'" + text + "' left out: '" + join(missing, "', '") + "' not in the dictionary");
      return;
    }
    add(std::move(words), c);
  }

  /// Adds "select part <words>" and "discard part <words>" meaning the part `reference` (a
  /// find_parts reference), for the verbs the dictionary has; a phrase that already means
  /// another part keeps that meaning, with a note.
  void add_part(const std::vector<std::string>& words, const std::string& reference) {
    for (const auto kind : {CommandKind::Select, CommandKind::Discard}) {
      Command c;
      c.kind = kind;
      c.target = Target::Part;
      c.part = reference;
      std::vector<std::string> w{kind == CommandKind::Select ? "select" : "discard", "part"};
      w.insert(w.end(), words.begin(), words.end());
      if (!dict.contains(w[0])) continue;
      const std::string text = join(w);
      if (const Phrase* prev = g.find(text); prev && prev->command.part != reference) {
        g.notes.push_back("'" + text + "' could mean '" + prev->command.part + "' or '" + reference + "'; it means '" +
                          prev->command.part + "'");
        continue;
      }
      add(std::move(w), c);
    }
  }
};

Command make(CommandKind k) {
  Command c;
  c.kind = k;
  return c;
}

// The fixed vocabulary of issue 4 (select, level n, hide cage, undo, ...), each phrase whose
// words the dictionary has.
void add_fixed_phrases(Builder& b, const GrammarOptions& options) {
  Command sel = make(CommandKind::Select), dis = make(CommandKind::Discard);
  sel.target = dis.target = Target::Hovered;
  b.fixed("select", sel);
  b.fixed("discard", dis);
  if (options.include_select_all) {
    Command sa = sel, da = dis;
    sa.target = da.target = Target::All;
    b.fixed("select all", sa);
    b.fixed("discard all", da);
  }
  for (int lv = 0; lv <= 9; ++lv) {
    Command c = make(CommandKind::Level);
    c.level = lv;
    b.fixed(std::string("level ") + kDigits[lv], c);
  }
  b.fixed("next level", make(CommandKind::NextLevel));
  b.fixed("previous level", make(CommandKind::PreviousLevel));
  for (const auto kind : {CommandKind::Hide, CommandKind::Show}) {
    const std::string verb = kind == CommandKind::Hide ? "hide" : "show";
    Command c = make(kind);
    c.view = ViewItem::Cage;
    b.fixed(verb + " cage", c);
    c.view = ViewItem::ControlPoints;
    b.fixed(verb + " control points", c);
    c.view = ViewItem::Texture;
    b.fixed(verb + " texture", c);
  }
  b.fixed("undo", make(CommandKind::Undo));
  b.fixed("redo", make(CommandKind::Redo));
  b.fixed("reset", make(CommandKind::Reset));
  Command save = make(CommandKind::Save);
  save.path = options.save_path;
  b.fixed("save", save);
  b.fixed("stop", make(CommandKind::Stop));
}

// The spoken form of every part, and which parts share one.
struct SpokenParts {
  std::vector<std::vector<std::string>> spoken;       ///< one entry per part: its words
  std::vector<bool> ok;                               ///< one entry per part: every word can be said
  std::map<std::string, std::vector<int>> by_spoken;  ///< spoken text -> speakable parts, in part order
};

// Spoken forms of the parts; a part that cannot be said goes into g.unspeakable.
SpokenParts spoken_parts(Builder& b, const std::vector<Part>& P) {
  SpokenParts sp;
  sp.spoken.resize(P.size());
  sp.ok.assign(P.size(), false);
  for (std::size_t i = 0; i < P.size(); ++i) {
    sp.spoken[i] = speakable_words(P[i].tag);
    UnspeakableName u{static_cast<int>(i), P[i].tag, {}};
    if (sp.spoken[i].empty()) {
      b.g.unspeakable.push_back(u);
      continue;
    }
    if (!b.speakable(sp.spoken[i], &u.missing_words, P[i].tag)) {
      b.g.unspeakable.push_back(std::move(u));
      continue;
    }
    sp.ok[i] = true;
    sp.by_spoken[join(sp.spoken[i])].push_back(static_cast<int>(i));
  }
  return sp;
}

// Duplicates: "nail one" ... for `members` (parts sharing one tag), in part order (find_parts'
// Tag[k]).
void add_numbered_duplicates(Builder& b, const PartHierarchy& parts, const SpokenParts& sp,
                             const std::vector<int>& members) {
  const Part& first = parts.parts[static_cast<std::size_t>(members[0])];
  for (std::size_t k = 0; k < members.size(); ++k) {
    auto w = sp.spoken[static_cast<std::size_t>(members[k])];
    for (const auto& n : number_words(std::to_string(k + 1))) w.push_back(n);
    // "Ear[2]" names the second Ear unless a part is tagged "Ear[2]" itself (the literal tag
    // wins in find_parts): then the index does.
    const std::string numbered = first.tag + "[" + std::to_string(k + 1) + "]";
    b.add_part(
        w, find_parts(parts, numbered) == std::vector<int>{members[k]} ? numbered : "#" + std::to_string(members[k]));
  }
}

// Duplicates: "<parent> <tag>" for those of `members` whose parent's spoken name tells them apart.
void add_parent_qualified(Builder& b, const std::vector<Part>& P, const SpokenParts& sp,
                          const std::vector<int>& members) {
  std::map<std::string, std::vector<int>> by_parent;
  for (const int m : members) {
    const int parent = P[static_cast<std::size_t>(m)].parent;
    if (parent < 0 || !sp.ok[static_cast<std::size_t>(parent)]) continue;
    auto w = sp.spoken[static_cast<std::size_t>(parent)];
    const auto& own = sp.spoken[static_cast<std::size_t>(m)];
    w.insert(w.end(), own.begin(), own.end());
    by_parent[join(w)].push_back(m);
  }
  for (const auto& [ptext, ms] : by_parent) {
    if (ms.size() != 1) continue;
    const int m = ms[0];
    auto w = sp.spoken[static_cast<std::size_t>(P[static_cast<std::size_t>(m)].parent)];
    const auto& own = sp.spoken[static_cast<std::size_t>(m)];
    w.insert(w.end(), own.begin(), own.end());
    // A path reaches exactly this part unless two parts share the same path.
    const auto same_path = std::count_if(
        P.begin(), P.end(), [&](const Part& q) { return lower(q.path) == lower(P[static_cast<std::size_t>(m)].path); });
    b.add_part(w, same_path == 1 ? P[static_cast<std::size_t>(m)].path : "#" + std::to_string(m));
  }
}

// The part phrases: each spoken name once (the first of parts that sound the same, with a note),
// and, when options ask, the numbered and parent-qualified names of duplicate tags.
void add_part_phrases(Builder& b, const PartHierarchy& parts, const GrammarOptions& options) {
  const auto& P = parts.parts;
  const SpokenParts sp = spoken_parts(b, P);
  for (const auto& [text, members] : sp.by_spoken) {
    const Part& first = P[static_cast<std::size_t>(members[0])];
    // A reference find_parts resolves to exactly these parts: the tag, unless the tag itself
    // reads as "#index" (then the index), or different tags sound the same.
    auto reference_of = [&](int i) {
      const Part& p = P[static_cast<std::size_t>(i)];
      return !p.tag.empty() && p.tag[0] == '#' ? "#" + std::to_string(i) : p.tag;
    };
    std::set<std::string> tags;
    for (const int m : members) tags.insert(lower(P[static_cast<std::size_t>(m)].tag));
    if (tags.size() > 1) {
      std::string list;
      for (const int m : members) list += (list.empty() ? "'" : ", '") + P[static_cast<std::size_t>(m)].tag + "'";
      b.g.notes.push_back("parts " + list + " sound the same ('" + text + "'); '" + text + "' means '" + first.tag +
                          "'");
    }
    b.add_part(sp.spoken[static_cast<std::size_t>(members[0])], reference_of(members[0]));
    if (members.size() < 2 || tags.size() > 1 || !options.disambiguate_duplicates) continue;

    // Duplicates: "nail one" ... in part order (find_parts' Tag[k]), and "<parent> <tag>"
    // where the parent's spoken name tells them apart.
    add_numbered_duplicates(b, parts, sp, members);
    add_parent_qualified(b, P, sp, members);
  }
}

}  // namespace

Grammar build_grammar(const PronouncingDictionary& dictionary, const PartHierarchy* parts,
                      const GrammarOptions& options) {
  Grammar g;
  Builder b{dictionary, g};
  add_fixed_phrases(b, options);
  if (!parts || !options.include_parts) return g;
  const bool can_say_part = dictionary.contains("part");
  if (!can_say_part) {
    g.notes.push_back("'part' is not in the dictionary: no part names");
    return g;
  }
  add_part_phrases(b, *parts, options);
  return g;
}

// ---- JSGF ----

std::string Grammar::jsgf() const {
  // Group phrases by family so the text reads like the vocabulary; every phrase appears once.
  std::vector<std::string> verbs, levels, views, edits, names;
  std::set<std::string> seen_names;
  for (const auto& p : phrases) {
    const std::string t = p.text();
    switch (p.command.kind) {
      case CommandKind::Select:
      case CommandKind::Discard:
        if (p.command.target == Target::Part) {
          const std::string name = join(std::vector<std::string>(p.words.begin() + 2, p.words.end()));
          if (seen_names.insert(name).second) names.push_back(name);
        } else {
          verbs.push_back(t);
        }
        break;
      case CommandKind::Level:
      case CommandKind::NextLevel:
      case CommandKind::PreviousLevel:
        levels.push_back(t);
        break;
      case CommandKind::Show:
      case CommandKind::Hide:
        views.push_back(t);
        break;
      default:
        edits.push_back(t);
        break;
    }
  }
  // Which verbs take part names (a dictionary may lack one of them).
  std::set<std::string> part_verbs;
  for (const auto& p : phrases)
    if ((p.command.kind == CommandKind::Select || p.command.kind == CommandKind::Discard) &&
        p.command.target == Target::Part)
      part_verbs.insert(p.words[0]);

  std::ostringstream s;
  s << "#JSGF V1.0;\n\ngrammar semcage;\n\n";
  std::vector<std::string> top;
  if (!verbs.empty()) top.push_back("<selection>");
  if (!part_verbs.empty() && !names.empty()) top.push_back("<part_selection>");
  if (!levels.empty()) top.push_back("<level>");
  if (!views.empty()) top.push_back("<view>");
  if (!edits.empty()) top.push_back("<edit>");
  s << "public <command> = " << (top.empty() ? "<VOID>" : join(top, " | ")) << ";\n\n";
  auto rule = [&](const char* name, const std::vector<std::string>& alts) {
    if (alts.empty()) return;
    s << "<" << name << "> = " << join(alts, "\n    | ") << ";\n";
  };
  rule("selection", verbs);
  if (!part_verbs.empty() && !names.empty()) {
    s << "<part_selection> = (" << join(std::vector<std::string>(part_verbs.rbegin(), part_verbs.rend()), " | ")
      << ") part <part>;\n";
    rule("part", names);
  }
  rule("level", levels);
  rule("view", views);
  rule("edit", edits);
  return s.str();
}

}  // namespace semcage::voice
