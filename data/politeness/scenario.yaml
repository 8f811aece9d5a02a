# Politeness training data of our own for the guide scenario, beside the NLU dataset
# (models/nlu/dataset.py, data/nlu/). Written as visitors type or an ASR transcribes: with and
# without punctuation and capitals. Labels follow /work/shared/design/scenario.md:
# 1 polite (softened request), 0 neutral (plain question / wish), -1 impolite (bare imperative,
# demand, urgency). Used for training only; the NLU held-out split is never trained on.
#
# relabel: scenario.md puts *could/would you* and *please inside a question* in the polite class;
# the NLU templates (data/nlu/templates.yaml) label "could you {vp}" and "would you {vp}" neutral
# (its hand-written held-out split labels "could you move forward a little" polite). These
# patterns (regex on the normalised text, applied to NLU examples labelled 0) restore
# scenario.md's rule for politeness training.
relabel:
  - pattern: '^(?:(?:ok|okay|hey|so|um|uh|hi|hello|excuse me)\s+)*(?:could|would) (?:you|u)\b'
    to: 1

examples:
  1:
    - Could you please show me the education department?
    - Would you please take me to the shop?
    - Excuse me, could you show me where the clinic is?
    - Sorry to bother you, but could you take me to tourism?
    - Would you mind taking me to the healthcare section, please?
    - I was wondering if you could show me the retail area.
    - Could you kindly guide me to the travel desk?
    - Hello! Could you take me to the education area, please?
    - if its not too much trouble could you show me the medical area
    - could u pls take me to the shop
    - Would it be possible to see the tourism department?
    - Thank you so much, that was lovely.
    - Thanks a lot for your help!
    - Thank you very much.
    - Hi, how are you?
    - no thanks
    - Could you please turn left?
    - Would you please move forward a little?
    - Could you go back a bit, please?
    - Excuse me, would you mind stopping for a second?
    - Yes please, I would love to see it, thank you.
    - Yes, that would be wonderful, thank you.
    - No thank you, that's very kind of you.
    - Sorry, could you wait a moment please?
    - Could you please tell me what I can visit here?
    - Would you be so kind as to show me the departments?
    - Please, could you show me the healthcare department?
    - Good morning! Would you take me to the classroom please?
    - Hi there, could you possibly show me the travel agency?
    - Could you show me the education department?
    - Would you take me to retail?
    - i was wondering if we could go to the clinic next
    - May I ask you to take me to the shop, please?
    - I would really appreciate it if you could show me healthcare.
    - Can you please show me the shop? Thank you!
    - Can you please take me to the tourism section?
    - excuse me robot could you please help me find education
    - That's very kind, thank you so much!
    - Kindly turn right, please.
    - Would you mind going back a little?
  0:
    - Can you show me the education department?
    - Can you take me to the shop?
    - Where is the healthcare department?
    - How do I get to tourism?
    - I want to see the retail section.
    - I'd like to go to the education area.
    - I would like to visit the clinic.
    - Where's the travel desk?
    - Can you turn right?
    - Will you go forward?
    - I want to go to the shop
    - what can you show me
    - What departments are there?
    - Is there a medical area here?
    - Which way is the classroom?
    - Yes.
    - No.
    - Ok.
    - Sure, let's go.
    - Hello.
    - Bye, see you.
    - Goodbye.
    - yes i would like to visit
    - Healthcare.
    - retail
    - the education one
    - Can you move back a bit?
    - I need to get to tourism.
    - I'm looking for the shop.
    - Do you know where the clinic is?
    - Let's go to the travel area.
    - Please go ahead.
    - Go back please.
    - Turn left, please.
    - Are you able to show me healthcare?
    - How can I get to the school?
    - I wanna see the shop
    - Is the tourism department far?
    - wait
    - stop
  -1:
    - Show me the education department.
    - Take me to the shop.
    - Take me to the retail section now!
    - Just take me to healthcare already.
    - Come on, show me tourism.
    - Hurry up and take me to the clinic.
    - You need to take me to the education area.
    - You must show me the shop right now.
    - You have to take me to tourism.
    - Move!
    - Go forward now.
    - Turn left. Now!
    - TAKE ME TO THE SHOP
    - Get me to the medical area, quick.
    - Bring me to retail immediately.
    - Stop wasting my time and show me the shop.
    - I said take me to healthcare!
    - show me the shop now
    - take me to education hurry up
    - come on just go
    - Go back, you stupid robot.
    - Just go already!
    - Lead me to the travel area.
    - Walk me to the classroom now.
    - Hurry up!
    - Get out of my way.
    - Are you deaf? Take me to the clinic!
    - This is useless, just show me tourism.
    - move it
    - Tell me what you can show me. Now.
    - Go to the shop.
    - Turn right.
    - Show me healthcare, and be quick about it.
    - Ugh, take me to retail already.
