#pragma once
// The spoken command language: the vocabulary of issue 4 with part names taken from the loaded
// annotations, as a list of phrases (each with the Command it means), a JSGF text, and the
// mapping from a recognised phrase back to parse_command-compatible text.
//
//   select | discard | select part <name> | discard part <name>
//   level zero ... level nine | next level | previous level
//   hide cage | show cage | hide control points | show control points
//   undo | redo | reset | save | stop
//
// Part names are made speakable: lower case, CamelCase and punctuation split into words,
// digits spelled ("Flower[2]" -> "flower two"). Every word must be in the pronouncing
// dictionary; a word that is not is guessed as a compound of two dictionary words
// ("lifebuoy" -> life + buoy) or spelled when it is a short all-capitals acronym, and
// otherwise the name is left out and reported in Grammar::unspeakable, never dropped silently.

#include <cstddef>
#include <istream>
#include <map>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "semcage/core/command.h"
#include "semcage/core/parts.h"

namespace semcage::voice {

/// A CMUdict-format pronouncing dictionary: "word PH1 PH2 ...", alternates as "word(2) ...".
/// Words are stored lower case; alternates keep their order.
class PronouncingDictionary {
public:
  /// Reads the dictionary file at `path`. Throws InputError(path, ...) when it cannot be
  /// opened, and as parse for a malformed line.
  static PronouncingDictionary load(const std::string& path);
  /// Reads a dictionary from `in`; `source` names it in errors. Empty lines and lines starting
  /// with '#' or ';' are skipped, as is a trailing "# comment". Throws InputError(source, line,
  /// ...) for a word with no pronunciation.
  static PronouncingDictionary parse(std::istream& in, const std::string& source = "<dict>");

  /// Whether `word` (lower case: words are stored so) has a pronunciation.
  bool contains(const std::string& word) const { return words_.count(word) > 0; }
  /// Pronunciations of `word` (lower case; phones separated by single spaces), in file order;
  /// empty when absent.
  const std::vector<std::string>& pronunciations(const std::string& word) const;
  /// Adds `phones` (single spaces, not checked) as another pronunciation of `word` (any case,
  /// stored lower case).
  void add(const std::string& word, const std::string& phones);
  /// Number of distinct words.
  std::size_t size() const { return words_.size(); }

private:
  std::unordered_map<std::string, std::vector<std::string>> words_;
};

/// One sentence of the language and what it means.
struct Phrase {
  std::vector<std::string> words;  ///< lower case, each in the dictionary (or in extra_words)
  Command command;                 ///< what saying it means
  std::string text() const;        ///< words joined by single spaces
};

/// A part name that could not be made speakable, and why.
struct UnspeakableName {
  int part = -1;                           ///< index into PartHierarchy::parts
  std::string tag;                         ///< the part's tag, as in the annotations
  std::vector<std::string> missing_words;  ///< words absent from the dictionary
};

/// Options of build_grammar.
struct GrammarOptions {
  /// parse_command needs a file for `save`; the spoken "save" writes here. Front ends set it to
  /// their output (the editor's -o).
  std::string save_path = "edited.obj";
  bool include_parts = true;        ///< "select part <name>" for the parts, when given them
  bool include_select_all = false;  ///< "select all" / "discard all" (not in issue 4's list)
  /// Duplicate tags (five "Nail"s) also get "nail one" ... ("Nail[1]") and, where it is unique,
  /// "<parent> <tag>" ("index finger nail" -> the path "Hand/Index finger/Nail").
  bool disambiguate_duplicates = true;
};

/// The spoken language: its phrases, what could not be said, and how to look a phrase up.
struct Grammar {
  std::vector<Phrase> phrases;               ///< fixed vocabulary first, then part names; texts unique
  std::vector<UnspeakableName> unspeakable;  ///< parts left out, in part order
  /// What was guessed or merged: compound splits, spelled acronyms, names that sound the same.
  std::vector<std::string> notes;
  /// Pronunciations the decoder must be given that the dictionary lacks (guessed words).
  std::map<std::string, std::string> extra_words;

  /// The phrase whose words are `spoken` (single spaces, lower case), or nullptr. The pointer
  /// is into phrases: valid while they are not changed.
  const Phrase* find(const std::string& spoken) const;
  /// Every distinct word, sorted.
  std::vector<std::string> vocabulary() const;
  /// The grammar as JSGF V1.0, public rule <command>; one alternative per phrase family.
  std::string jsgf() const;

  std::unordered_map<std::string, std::size_t> index;  ///< phrase text -> position in phrases
};

/// Builds the language from the fixed vocabulary and, when given, the parts' names. Words of
/// the fixed vocabulary that the dictionary lacks are reported in notes and their phrases left
/// out (a tiny test dictionary may lack some).
///
/// Inputs:
///   dictionary  the pronouncing dictionary every word must be in (or be guessed from)
///   parts       the part hierarchy whose tags become names; nullptr for none (not kept)
///   options     save path, which phrase families to include
/// Returns the grammar; part names are left out (with a note) when the dictionary lacks "part".
/// Throws nothing: what cannot be said is reported in the result.
Grammar build_grammar(const PronouncingDictionary& dictionary, const PartHierarchy* parts = nullptr,
                      const GrammarOptions& options = {});

/// "Index finger" -> {"index", "finger"}; "LeftFoot_2" -> {"left", "foot", "two"};
/// "Flower[2]" -> {"flower", "two"}; "bob's" -> {"bob's"}; "&" -> "and". Empty for a name
/// with no letters or digits. `name` is any UTF-8 text; non-ASCII bytes stay inside their word.
/// Throws nothing.
std::vector<std::string> speakable_words(const std::string& name);

/// 0..99 as words ("twenty one" is {"twenty", "one"}); larger numbers digit by digit. `digits`
/// must hold only '0'..'9' (not checked); leading zeros are dropped; empty gives empty.
std::vector<std::string> number_words(const std::string& digits);

/// The parse_command text for a recognised phrase ("select part index finger" ->
/// `select part "Index finger"`), or nullopt when the phrase is not in the grammar. `spoken` is
/// lower case, words separated by single spaces, as Grammar::find takes it. Throws nothing.
std::optional<std::string> command_text(const Grammar& grammar, const std::string& spoken);

}  // namespace semcage::voice
