// Grammar generation and the phrase -> command mapping, with a small dictionary built here (no
// model needed), plus one check against the real dictionary when the model is installed.

#include <gtest/gtest.h>

#include <jsgf.h>

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "semcage/core/command.h"
#include "semcage/core/error.h"
#include "semcage/voice/grammar.h"
#include "semcage/voice/recognizer.h"

namespace semcage::voice {
namespace {

// Enough of CMUdict for the fixed vocabulary and a few part names.
const char* kDict = R"(select S AH L EH K T
discard D IH S K AA R D
part P AA R T
level L EH V AH L
zero Z IH R OW
zero(2) Z IY R OW
one W AH N
two T UW
three TH R IY
four F AO R
five F AY V
six S IH K S
seven S EH V AH N
eight EY T
nine N AY N
next N EH K S T
previous P R IY V IY AH S
hide HH AY D
show SH OW
cage K EY JH
control K AH N T R OW L
points P OY N T S
texture T EH K S CH ER
undo AH N D UW
redo R IY D UW
reset R IY S EH T
save S EY V
stop S T AA P
all AO L
hand HH AE N D
index IH N D EH K S
finger F IH NG G ER
thumb TH AH M
nail N EY L
flower F L AW ER
left L EH F T
foot F UH T
life L AY F
buoy B UW IY
duck D AH K
c S IY
p P IY
u Y UW
twenty T W EH N T IY
)";

PronouncingDictionary dict() {
  std::istringstream in(kDict);
  return PronouncingDictionary::parse(in, "test.dict");
}

Part part(const std::string& tag, int parent, int level, const std::string& path) {
  Part p;
  p.tag = tag;
  p.parent = parent;
  p.level = level;
  p.path = path;
  return p;
}

PartHierarchy hand() {
  PartHierarchy h;
  h.parts = {part("Hand", -1, 0, "Hand"),           part("Index finger", 0, 1, "Hand/Index finger"),
             part("Thumb", 0, 1, "Hand/Thumb"),     part("Nail", 1, 2, "Hand/Index finger/Nail"),
             part("Nail", 2, 2, "Hand/Thumb/Nail"), part("Xyzzy handle", 0, 1, "Hand/Xyzzy handle")};
  return h;
}

std::string command_for(const Grammar& g, const std::string& spoken) {
  return command_text(g, spoken).value_or("<none>");
}

TEST(VoiceDictionary, ParsesAlternatesCommentsAndCase) {
  std::istringstream in("Zero Z IH R OW\nzero(2) Z IY R OW # a comment\n;;; header\n\nhello HH AH L OW\n");
  const auto d = PronouncingDictionary::parse(in);
  ASSERT_TRUE(d.contains("zero"));
  EXPECT_EQ(d.pronunciations("zero"), (std::vector<std::string>{"Z IH R OW", "Z IY R OW"}));
  EXPECT_TRUE(d.contains("hello"));
  EXPECT_FALSE(d.contains("Zero"));  // stored lower case; callers look up lower case
  EXPECT_TRUE(d.pronunciations("nothing").empty());
}

TEST(VoiceDictionary, AWordWithoutPhonesIsAnErrorWithItsLine) {
  std::istringstream in("select S AH L EH K T\nbroken\n");
  try {
    PronouncingDictionary::parse(in, "x.dict");
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 2u);
    EXPECT_NE(std::string(e.what()).find("broken"), std::string::npos);
  }
}

TEST(VoiceGrammar, SpeakableWordsSplitCaseDigitsAndBrackets) {
  using V = std::vector<std::string>;
  EXPECT_EQ(speakable_words("Index finger"), (V{"index", "finger"}));
  EXPECT_EQ(speakable_words("Flower[2]"), (V{"flower", "two"}));
  EXPECT_EQ(speakable_words("LeftFoot_12"), (V{"left", "foot", "twelve"}));
  EXPECT_EQ(speakable_words("finger21"), (V{"finger", "twenty", "one"}));
  EXPECT_EQ(speakable_words("HTMLParser"), (V{"html", "parser"}));
  EXPECT_EQ(speakable_words("bob's  hat"), (V{"bob's", "hat"}));
  EXPECT_EQ(speakable_words("'quoted'"), (V{"quoted"}));
  EXPECT_EQ(speakable_words("Salt & pepper"), (V{"salt", "and", "pepper"}));
  EXPECT_EQ(speakable_words("Hand/Index finger/Nail"), (V{"hand", "index", "finger", "nail"}));
  EXPECT_EQ(speakable_words("Part 007"), (V{"part", "seven"}));
  EXPECT_TRUE(speakable_words("--- ()").empty());
  // A UTF-8 letter stays in its word (which the dictionary will not have), not dropped.
  EXPECT_EQ(speakable_words("\xC3\x89paule gauche"), (V{"\xC3\x89paule", "gauche"}));
}

TEST(VoiceGrammar, NumberWords) {
  using V = std::vector<std::string>;
  EXPECT_EQ(number_words("0"), V{"zero"});
  EXPECT_EQ(number_words("13"), V{"thirteen"});
  EXPECT_EQ(number_words("40"), V{"forty"});
  EXPECT_EQ(number_words("99"), (V{"ninety", "nine"}));
  EXPECT_EQ(number_words("123"), (V{"one", "two", "three"}));
}

TEST(VoiceGrammar, FixedVocabularyMapsToParseableCommands) {
  const Grammar g = build_grammar(dict());
  EXPECT_EQ(command_for(g, "select"), "select");
  EXPECT_EQ(command_for(g, "discard"), "discard");
  EXPECT_EQ(command_for(g, "level two"), "level 2");
  EXPECT_EQ(command_for(g, "level zero"), "level 0");
  EXPECT_EQ(command_for(g, "level nine"), "level 9");
  EXPECT_EQ(command_for(g, "next level"), "next level");
  EXPECT_EQ(command_for(g, "previous level"), "previous level");
  EXPECT_EQ(command_for(g, "hide cage"), "hide cage");
  EXPECT_EQ(command_for(g, "show control points"), "show control points");
  EXPECT_EQ(command_for(g, "hide texture"), "hide texture");
  EXPECT_EQ(command_for(g, "show texture"), "show texture");
  EXPECT_EQ(command_for(g, "undo"), "undo");
  EXPECT_EQ(command_for(g, "redo"), "redo");
  EXPECT_EQ(command_for(g, "reset"), "reset");
  EXPECT_EQ(command_for(g, "stop"), "stop");
  EXPECT_EQ(command_for(g, "save"), "save \"edited.obj\"");
  EXPECT_EQ(command_for(g, "select all"), "<none>");  // not in issue 4's list unless asked for
  EXPECT_EQ(command_for(g, "level ten"), "<none>");
  EXPECT_EQ(command_for(g, "level"), "<none>");
  EXPECT_EQ(g.phrases.size(), 25u);
  // Every phrase's text parses back to exactly its command.
  for (const auto& p : g.phrases) {
    const std::string text = to_string(p.command);
    EXPECT_EQ(parse_command(text), p.command) << text;
  }
}

TEST(VoiceGrammar, OptionsChangeSaveAndAddSelectAll) {
  GrammarOptions o;
  o.save_path = "out dir/hand edited.obj";
  o.include_select_all = true;
  const Grammar g = build_grammar(dict(), nullptr, o);
  EXPECT_EQ(command_for(g, "save"), "save \"out dir/hand edited.obj\"");
  EXPECT_EQ(parse_command(command_for(g, "save")).path, "out dir/hand edited.obj");
  EXPECT_EQ(command_for(g, "select all"), "select all");
  EXPECT_EQ(command_for(g, "discard all"), "discard all");
}

TEST(VoiceGrammar, PartNamesBecomeSpeakableAndMapBackToTheirTag) {
  const PartHierarchy h = hand();
  const Grammar g = build_grammar(dict(), &h);
  EXPECT_EQ(command_for(g, "select part index finger"), "select part \"Index finger\"");
  EXPECT_EQ(command_for(g, "discard part thumb"), "discard part \"Thumb\"");
  EXPECT_EQ(command_for(g, "select part hand"), "select part \"Hand\"");
  // Duplicates: the bare tag (resolved at the current level by the session), Tag[k], and the
  // parent's name in front where that tells them apart.
  EXPECT_EQ(command_for(g, "select part nail"), "select part \"Nail\"");
  EXPECT_EQ(command_for(g, "select part nail one"), "select part \"Nail[1]\"");
  EXPECT_EQ(command_for(g, "select part nail two"), "select part \"Nail[2]\"");
  EXPECT_EQ(command_for(g, "select part thumb nail"), "select part \"Hand/Thumb/Nail\"");
  EXPECT_EQ(command_for(g, "discard part index finger nail"), "discard part \"Hand/Index finger/Nail\"");
  const Command c = parse_command(command_for(g, "select part index finger"));
  EXPECT_EQ(c.kind, CommandKind::Select);
  EXPECT_EQ(c.target, Target::Part);
  EXPECT_EQ(c.part, "Index finger");
  EXPECT_EQ(find_parts(h, c.part), std::vector<int>{1});
  EXPECT_EQ(find_parts(h, parse_command(command_for(g, "select part nail two")).part), std::vector<int>{4});
  EXPECT_EQ(find_parts(h, parse_command(command_for(g, "select part thumb nail")).part), std::vector<int>{4});
}

TEST(VoiceGrammar, NamesWithUnknownWordsAreReportedNotDropped) {
  const PartHierarchy h = hand();
  const Grammar g = build_grammar(dict(), &h);
  ASSERT_EQ(g.unspeakable.size(), 1u);
  EXPECT_EQ(g.unspeakable[0].part, 5);
  EXPECT_EQ(g.unspeakable[0].tag, "Xyzzy handle");
  EXPECT_EQ(g.unspeakable[0].missing_words, (std::vector<std::string>{"xyzzy", "handle"}));
  EXPECT_EQ(command_for(g, "select part xyzzy handle"), "<none>");
}

TEST(VoiceGrammar, CompoundsAndAcronymsAreGuessedAndNoted) {
  PartHierarchy h;
  h.parts = {part("Duck lifebuoy", -1, 0, "Duck lifebuoy"), part("CPU", 0, 1, "Duck lifebuoy/CPU")};
  const Grammar g = build_grammar(dict(), &h);
  EXPECT_TRUE(g.unspeakable.empty());
  EXPECT_EQ(command_for(g, "select part duck lifebuoy"), "select part \"Duck lifebuoy\"");
  EXPECT_EQ(command_for(g, "select part cpu"), "select part \"CPU\"");
  ASSERT_TRUE(g.extra_words.count("lifebuoy"));
  EXPECT_EQ(g.extra_words.at("lifebuoy"), "L AY F B UW IY");
  EXPECT_EQ(g.extra_words.at("cpu"), "S IY P IY Y UW");
  EXPECT_EQ(g.notes.size(), 2u);
}

TEST(VoiceGrammar, TagsThatSoundTheSameAreNoted) {
  PartHierarchy h;
  h.parts = {part("Hand", -1, 0, "Hand"), part("Left foot", 0, 1, "Hand/Left foot"),
             part("LeftFoot", 0, 1, "Hand/LeftFoot")};
  const Grammar g = build_grammar(dict(), &h);
  EXPECT_EQ(command_for(g, "select part left foot"), "select part \"Left foot\"");
  ASSERT_FALSE(g.notes.empty());
  EXPECT_NE(g.notes[0].find("sound the same"), std::string::npos);
}

// A part whose name has a letter outside ASCII is reported as unspeakable, naming the word, not
// said as what is left of it.
TEST(VoiceGrammar, ANameWithANonAsciiLetterIsReportedWhole) {
  PartHierarchy h;
  h.parts = {part("Hand", -1, 0, "Hand"), part("\xC3\x89nail", 0, 1, "Hand/\xC3\x89nail")};
  const Grammar g = build_grammar(dict(), &h);
  ASSERT_EQ(g.unspeakable.size(), 1u);
  EXPECT_EQ(g.unspeakable[0].missing_words, (std::vector<std::string>{"\xC3\x89nail"}));
  EXPECT_EQ(command_for(g, "select part nail"), "<none>");
}

// Duplicates are numbered "Nail[k]" -- unless a part is tagged so itself: then the numbered
// phrase reaches the duplicate by its index, not the literal part.
TEST(VoiceGrammar, ANumberedDuplicateIsNotTakenByALiteralTag) {
  PartHierarchy h;
  h.parts = {part("Hand", -1, 0, "Hand"), part("Nail", 0, 1, "Hand/Nail"), part("Nail", 0, 1, "Hand/Nail"),
             part("Nail[2]", 0, 1, "Hand/Nail[2]")};
  const Grammar g = build_grammar(dict(), &h);
  EXPECT_EQ(find_parts(h, parse_command(command_for(g, "select part nail one")).part), std::vector<int>{1});
  EXPECT_EQ(find_parts(h, parse_command(command_for(g, "select part nail two")).part), std::vector<int>{2});
}

TEST(VoiceGrammar, AHashTagIsReachedByIndex) {
  PartHierarchy h;
  h.parts = {part("Hand", -1, 0, "Hand"), part("#2", 0, 1, "Hand/#2")};
  const Grammar g = build_grammar(dict(), &h);
  EXPECT_EQ(command_for(g, "select part two"), "select part \"#1\"");
}

TEST(VoiceGrammar, MissingFixedWordsLeaveTheirPhrasesOut) {
  std::istringstream in("select S AH L EH K T\nundo AH N D UW\n");
  const auto d = PronouncingDictionary::parse(in);
  const Grammar g = build_grammar(d);
  EXPECT_EQ(g.phrases.size(), 2u);
  EXPECT_FALSE(g.notes.empty());
}

TEST(VoiceGrammar, JsgfListsEveryPhraseAndParses) {
  const PartHierarchy h = hand();
  const Grammar g = build_grammar(dict(), &h);
  const std::string text = g.jsgf();
  EXPECT_NE(text.find("#JSGF V1.0;"), std::string::npos);
  EXPECT_NE(text.find("public <command>"), std::string::npos);
  EXPECT_NE(text.find("index finger"), std::string::npos);
  EXPECT_NE(text.find("thumb nail"), std::string::npos);
  EXPECT_NE(text.find("level nine"), std::string::npos);
  jsgf_t* j = jsgf_parse_string(text.c_str(), nullptr);
  ASSERT_NE(j, nullptr) << text;
  EXPECT_NE(jsgf_get_public_rule(j), nullptr);
  jsgf_grammar_free(j);
}

TEST(VoiceGrammar, RealDictionaryCoversTheVocabularyAndTheSeedNames) {
  const std::string path = default_model_dir() + "/en-us/cmudict-en-us.dict";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no pronouncing dictionary at " << path;
  const auto d = PronouncingDictionary::load(path);
  PartHierarchy h;
  int k = 0;
  for (const char* t :
       {"Hand", "Little finger", "Ring finger", "Medium finger", "Index finger", "Thumb", "Wrist", "Palm", "Teapot",
        "Spout", "Handle", "Knob", "Flower", "Duck lifebuoy", "Beak", "Critter", "Snout", "Left foot", "Right foot"}) {
    h.parts.push_back(part(t, k == 0 ? -1 : 0, k == 0 ? 0 : 1, t));
    ++k;
  }
  const Grammar g = build_grammar(d, &h);
  EXPECT_TRUE(g.unspeakable.empty());
  EXPECT_EQ(g.phrases.size(), 25u + 2u * h.parts.size());
}

}  // namespace
}  // namespace semcage::voice
