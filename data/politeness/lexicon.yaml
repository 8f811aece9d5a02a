# Word lists behind the politeness strategies (models/politeness/strategies.py).
# After Danescu-Niculescu-Mizil et al. (ACL 2013), "A computational approach to politeness",
# Table 3, plus the guide-scenario cues of /work/shared/design/scenario.md (bare imperatives,
# demands, urgency). Our own short lists: the 2013 paper used the Liu et al. opinion lexicon,
# which is not shipped here. Lower case; multi-word entries are matched as phrases.
gratitude: [thank, thanks, thx, thanx, ty, appreciate, appreciated, grateful, cheers]
deference: [great, good, nice, interesting, cool, excellent, awesome, wonderful, fantastic, lovely]
greeting: [hi, hello, hey, hiya, howdy, greetings, "good morning", "good afternoon", "good evening"]
apologizing: [sorry, oops, woops, whoops, "excuse me", "forgive me", apologies, apologise, apologize,
  "pardon me", "pardon", "my bad", "sorry to bother you"]
hedges: [think, thought, believe, suggest, maybe, perhaps, possibly, probably, guess, seem, seems,
  somewhat, "sort of", "kind of", presumably, apparently, hopefully, "i wonder", wondering, might]
factuality: ["in fact", actually, really, "the point", "the reality", "the truth", obviously,
  clearly, honestly, seriously]
deferential_phrase: ["would you mind", "do you mind", "i was wondering", "i wonder if", kindly,
  "if it's not too much trouble", "if its not too much trouble", "if you don't mind",
  "if you dont mind", "if possible", "when you have a moment", "when you get a chance",
  "if you have time", "would it be possible", "is it possible", "would you be so kind",
  "sorry to bother you", "if you could", "i'd appreciate", "i would appreciate"]
wish: ["i want", "i wanna", "i'd like", "i would like", "id like", "i need", "i'm looking for",
  "im looking for", "i am looking for", "i'd love", "i would love", "where is", "where's",
  "wheres", "how do i", "how can i", "which way"]
demand: ["you need to", "you must", "you have to", "you better", "you'd better", "you should",
  "you gotta", "i said", "i told you", "do it", "just do", "what are you waiting for",
  "are you deaf", "are you stupid", "useless", "stupid", "idiot", "dumb", "damn", "hell"]
urgency: [now, "right now", hurry, asap, immediately, already, "come on", quick, quickly, fast,
  "move it", "get going", "chop chop", "at once", "this instant", "for god's sake", "ffs", "jeez",
  "geez", "ugh"]
imperative_verbs: [show, take, go, bring, lead, tell, move, turn, get, give, stop, come, walk, guide,
  drive, head, hurry, wait, find, explain, answer, let, list, help, follow, fix, check, look,
  read, do, stay, keep, back, step, put, make, describe, say, halt, roll, run, proceed, escort,
  point, direct, continue, navigate,
  # motion and other bare commands visitors give the robot
  spin, rotate, freeze, reverse, face, advance, shift, quit, leave, repeat, speak, talk, shut,
  slow, speed, hand, send, open, play, sing, dance, pick, choose, skip, cross, enter, sit, stand,
  pull, push, watch, listen, hop, scoot, wheel, swing, pivot, reroute]
positive: [good, great, nice, excellent, wonderful, awesome, lovely, amazing, fantastic, glad,
  happy, helpful, perfect, best, better, brilliant, kind, fine, fair, interesting, pleasure,
  welcome, enjoy, love, like, correct, right, useful, impressive, superb, appreciate, well]
negative: [bad, wrong, terrible, awful, horrible, stupid, useless, idiot, dumb, annoying, hate,
  problem, problems, mistake, error, worse, worst, ridiculous, nonsense, lazy, slow, boring,
  rude, pathetic, crap, garbage, rubbish, poor, disagree, fail, failed, broken, vandalism,
  nothing, never, ugly, silly, shut, damn, hell]
# Sarcastic thanks and praise: not gratitude but a put-down (scored like a demand).
sarcasm: ["for nothing", "thanks a lot for nothing", "yeah right", "great job genius", "nice going",
  "well done genius", "thanks for wasting my time", "wow thanks a lot", "real helpful", "so helpful not",
  "big help", "not helpful at all", "what a help", "very funny", "oh great another", "some guide you are",
  "genius"]
# Blunt refusals and brush-offs (scenario.md: impolite like a demand); a soft "maybe not" or
# "no thanks" is not one.
dismissive: ["no way", "forget it", "whatever", "shut up", "go away", "leave me alone", "i don't care",
  "i dont care", "who cares", "boring", "enough", "waste of time", "not again", "don't bother",
  "dont bother", "get lost", "buzz off", "piss off", "don't care", "nobody asked", "not interested",
  "give it a rest", "spare me", "zip it", "pointless", "no no no", "ugh no", "nah forget it"]
